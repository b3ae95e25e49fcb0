# Helpers shared by the tests: paths to ../shared, temporary folders, running the CLI, test
# audio, probing the videos written.
add_library(headmotion_test_support STATIC support/test_support.cc support/test_audio.cc
            support/ffprobe.cc)
target_include_directories(headmotion_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(headmotion_test_support PUBLIC GTest::gtest headmotion::core
                      PRIVATE PkgConfig::SNDFILE)
target_compile_definitions(headmotion_test_support PRIVATE
    HEADMOTION_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
    HEADMOTION_CLI_PATH="$<TARGET_FILE:headmotion_cli>")

headmotion_test_pch()

# The unit tests of a stage, <stage>/*_test.cc, make one test executable <stage>_test linked
# against that stage alone (and the stages it depends on), so that a test reaching into a later
# stage fails to link. Its files are compiled as unity units as the stages are.
foreach(stage core archive audio pitch prosody motion corpus database synthesis render evaluation
        live)
  file(GLOB stage_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cc)
  headmotion_test(NAME ${stage}_test SOURCES ${stage_tests}
                  DEPS headmotion::${stage} PkgConfig::SNDFILE LABELS ${stage})
  headmotion_unity(${stage}_test)
endforeach()

# The overlay test draws into cairo surfaces itself.
target_link_libraries(render_test PRIVATE PkgConfig::CAIRO)
# The MATLAB importer's test writes its files with matio.
target_link_libraries(motion_test PRIVATE PkgConfig::MATIO)

# CLI tests run the built binary and check output files and exit codes: they need the core and
# the test support, and the stage of the files they read back.
set(cli_test_deps_export_cli_test headmotion::motion)
set(cli_test_deps_import_cli_test headmotion::motion)
set(cli_test_deps_blender_test headmotion::motion)
set(cli_test_deps_synth_cli_test headmotion::database)
set(cli_test_deps_direction_cli_test headmotion::motion)
set(cli_test_deps_cues_cli_test headmotion::motion)
set(cli_test_deps_play_cli_test headmotion::motion)
set(cli_test_deps_live_cli_test headmotion::motion headmotion::audio)
set(cli_test_deps_video_cli_test headmotion::motion)
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
foreach(test_source ${cli_tests})
  get_filename_component(test_name ${test_source} NAME_WE)
  headmotion_test(NAME cli_${test_name} SOURCES ${test_source}
                  DEPS headmotion::core ${cli_test_deps_${test_name}} PkgConfig::SNDFILE
                  LABELS cli)
  add_dependencies(cli_${test_name} headmotion_cli)
endforeach()
# The video tests skip without the face tracker's npm package (make facemesh-deps).
target_compile_definitions(cli_video_cli_test PRIVATE
    HEADMOTION_FACEMESH_DIR="${PROJECT_SOURCE_DIR}/facemesh")
set_tests_properties(cli_video_cli_test PROPERTIES LABELS "cli;video")
# Blender's own importers read the exported files: label blender too, so that the sanitizer
# run can leave out this check of file compatibility (the exporters run under the sanitizers in
# motion_test, export_test.cc), which spends its minute and a half in Blender, not in headmotion.
set_tests_properties(cli_blender_test PROPERTIES LABELS "cli;blender")
# The add-on test installs the add-on from the zip the build makes.
add_dependencies(cli_blender_test headmotion_blender_addon)
target_compile_definitions(cli_blender_test PRIVATE
                           HEADMOTION_BLENDER_ADDON_ZIP="${HEADMOTION_BLENDER_ADDON_ZIP}")
set_tests_properties(cli_live_cli_test PROPERTIES LABELS "cli;live")

# The browser viewer's end-to-end test (viewer/test/viewer.test.mjs): headless Chromium driven
# by playwright-core (npm ci --prefix viewer, `make viewer-deps`). It exits 77, a skip, when the
# npm modules, Chromium or the LibriVox recording are missing; without node it skips here.
find_program(HEADMOTION_NODE node)
if(HEADMOTION_NODE)
  add_test(NAME viewer_e2e
           COMMAND ${HEADMOTION_NODE} ${PROJECT_SOURCE_DIR}/viewer/test/viewer.test.mjs
                   --cli $<TARGET_FILE:headmotion_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/viewer)
else()
  add_test(NAME viewer_e2e COMMAND sh -c "echo 'SKIP: node not found'; exit 77")
endif()
# The viewer's live mode against `headmotion play --send ws://` (viewer/test/live.test.mjs).
if(HEADMOTION_NODE)
  add_test(NAME viewer_live_e2e
           COMMAND ${HEADMOTION_NODE} ${PROJECT_SOURCE_DIR}/viewer/test/live.test.mjs
                   --cli $<TARGET_FILE:headmotion_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/viewer-live)
else()
  add_test(NAME viewer_live_e2e COMMAND sh -c "echo 'SKIP: node not found'; exit 77")
endif()
set_tests_properties(viewer_live_e2e PROPERTIES LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 120
                     RESOURCE_LOCK viewer_browser)
set_tests_properties(viewer_e2e PROPERTIES LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 300
                     RESOURCE_LOCK viewer_browser)

# The C API as a C11 program uses it (tests/c_api): compiled as strict C11, linked against the
# shared library, run in the release and the sanitizer builds (a leak or a use after free
# through the handles fails it there).
if(TARGET headmotion_c)
  add_executable(c_api_test c_api/c_api_test.c)
  set_target_properties(c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                        C_EXTENSIONS OFF)
  target_compile_options(c_api_test PRIVATE -Wall -Wextra -pedantic -Werror)
  target_compile_definitions(c_api_test PRIVATE
      HM_TEST_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
      HM_TEST_CLI="$<TARGET_FILE:headmotion_cli>")
  target_link_libraries(c_api_test PRIVATE headmotion::headmotion_c PkgConfig::SNDFILE
                        Threads::Threads m)
  add_dependencies(c_api_test headmotion_cli)
  if(HEADMOTION_SANITIZE)
    # The library's C++ code carries UBSan's C++ checks (vptr, function types), whose runtime
    # the C driver does not link; the release build links the program as C.
    set_target_properties(c_api_test PROPERTIES LINKER_LANGUAGE CXX)
  endif()
  add_test(NAME c_api_test COMMAND c_api_test)
  # HEADMOTION_DB empty: the built-in database is found beside the library, as installed.
  set_tests_properties(c_api_test PROPERTIES LABELS c_api ENVIRONMENT "HEADMOTION_DB=")
  # Only hm_* symbols exported, the SONAME with the ABI version, the pkg-config file.
  add_test(NAME c_api_library_test
           COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:headmotion_c>
                   -DSONAME=$<TARGET_SONAME_FILE_NAME:headmotion_c> -DNM=${CMAKE_NM}
                   -DREADELF=${CMAKE_READELF}
                   -DPC_FILE=${PROJECT_BINARY_DIR}/bindings/c/headmotion-c.pc
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/c_api/check_library.cmake)
  set_tests_properties(c_api_library_test PROPERTIES LABELS c_api)
  # Installed into an empty prefix, the C example of docs/embedding.md built with pkg-config and
  # run (not in the sanitizer build: the example is compiled without the sanitizers).
  if(NOT HEADMOTION_SANITIZE)
    add_test(NAME c_api_install_test
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/c_api_install
                     -DC_COMPILER=${CMAKE_C_COMPILER}
                     -DAUDIO=${HEADMOTION_SHARED_DIR}/corpus/styletalk/feifeili_clip1.wav
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/c_api/install_test.cmake)
    set_tests_properties(c_api_install_test PROPERTIES LABELS c_api SKIP_REGULAR_EXPRESSION
                         "SKIP: ")
  endif()
endif()

# The Python package (tests/python, pytest): one CTest test per test file, on the package in
# the build tree (no install needed). Not in the sanitizer run: an ASan-built extension needs
# the sanitizer runtime preloaded into an uninstrumented python.
if(HEADMOTION_BUILD_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test_file ${python_tests})
    get_filename_component(stem ${test_file} NAME_WE)
    string(REGEX REPLACE "^test_" "" stem ${stem})
    add_test(NAME python_${stem}_test
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python_${stem}_test PROPERTIES LABELS python ENVIRONMENT
        "PYTHONPATH=${HEADMOTION_PYTHON_PACKAGE_PARENT};PYTHONDONTWRITEBYTECODE=1;HEADMOTION_DB=;HEADMOTION_CLI=$<TARGET_FILE:headmotion_cli>;HEADMOTION_SHARED_DIR=${HEADMOTION_SHARED_DIR};HEADMOTION_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

# The longest tests start first, so that the run does not end with one core waiting for a
# test started last. CTest orders by COST until it has timings of its own (a clean clone has
# none); the values are seconds measured on the 2-core machine, release and sanitizer build.
if(HEADMOTION_SANITIZE)
  set(headmotion_test_costs cli_file_safety_cli_test 72 pitch_test 38 cli_synth_cli_test 35
      cli_render_cli_test 32 motion_test 25 render_test 23 cli_direction_cli_test 14
      synthesis_test 13)
else()
  set(headmotion_test_costs cli_file_safety_cli_test 43 cli_blender_test 28 viewer_e2e 24
      viewer_live_e2e 7 cli_play_cli_test 6 cli_synth_cli_test 6 cli_render_cli_test 5
      render_test 5)
endif()
while(headmotion_test_costs)
  list(POP_FRONT headmotion_test_costs test cost)
  if(TEST ${test})
    set_tests_properties(${test} PROPERTIES COST ${cost})
  endif()
endwhile()
