# libFuzzer targets: every fuzz_*.cc here is one fuzzer over one parser.
# Build with the `fuzz` preset (clang); scripts/run-fuzzers.sh runs each briefly.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cc)
foreach(fuzz_source ${fuzz_sources})
  get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
  add_executable(${fuzz_name} ${fuzz_source})
  target_link_libraries(${fuzz_name} PRIVATE headmotion::headmotion)
  target_include_directories(${fuzz_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
endforeach()
