include(GoogleTest)

# Helpers shared by the tests: paths to ../shared, temporary folders, running the CLI.
add_library(headmotion_test_support STATIC support/test_support.cc support/test_audio.cc)
target_include_directories(headmotion_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(headmotion_test_support PUBLIC GTest::gtest headmotion::core
                      PRIVATE PkgConfig::SNDFILE)
target_compile_definitions(headmotion_test_support PRIVATE
    HEADMOTION_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
    HEADMOTION_CLI_PATH="$<TARGET_FILE:headmotion_cli>")

# Every <stage>/*_test.cc becomes one test executable linked against that stage.
foreach(stage core archive audio pitch prosody motion corpus database synthesis render evaluation)
  file(GLOB stage_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cc)
  foreach(test_source ${stage_tests})
    get_filename_component(test_name ${test_source} NAME_WE)
    headmotion_test(NAME ${stage}_${test_name} SOURCES ${test_source}
                    DEPS headmotion::headmotion PkgConfig::SNDFILE LABELS ${stage})
  endforeach()
endforeach()

# CLI tests run the built binary and check output files and exit codes.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
foreach(test_source ${cli_tests})
  get_filename_component(test_name ${test_source} NAME_WE)
  headmotion_test(NAME cli_${test_name} SOURCES ${test_source}
                  DEPS headmotion::headmotion LABELS cli)
  add_dependencies(cli_${test_name} headmotion_cli)
  target_link_libraries(cli_${test_name} PRIVATE PkgConfig::SNDFILE)
endforeach()
