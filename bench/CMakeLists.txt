# Benchmarks are not tests: Google Benchmark targets and peer-comparison tools.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(bench_source ${bench_sources})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_compile_options(${bench_name} PRIVATE ${HEADMOTION_TEST_WARNINGS})
  target_compile_definitions(${bench_name} PRIVATE HEADMOTION_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
      HEADMOTION_DEFAULT_DB_FILE="${HEADMOTION_DEFAULT_DB_FILE}")
  target_include_directories(${bench_name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${bench_name} PRIVATE headmotion::headmotion benchmark::benchmark)
endforeach()
