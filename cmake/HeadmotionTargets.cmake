# Helpers that give every stage the same shape:
#   headmotion_module(NAME <stage> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#     -> static library headmotion_<stage>, alias headmotion::<stage>
#   headmotion_test(NAME <name> SOURCES ... [DEPS ...] [LABELS ...])
#     -> GoogleTest executable registered with CTest as one test (docs/testing.md)

set(HEADMOTION_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC PR 105329).
  list(APPEND HEADMOTION_WARNINGS -Wno-restrict)
endif()
# Tests and benchmarks keep the main warnings but not the numeric-conversion ones, which
# fire on every literal comparison in test code.
set(HEADMOTION_TEST_WARNINGS -Wall -Wextra -Wpedantic -Wno-sign-compare)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND HEADMOTION_TEST_WARNINGS -Wno-restrict)
endif()
if(HEADMOTION_WERROR)
  list(APPEND HEADMOTION_WARNINGS -Werror)
  list(APPEND HEADMOTION_TEST_WARNINGS -Werror)
endif()

if(HEADMOTION_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HEADMOTION_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(HEADMOTION_ALL_MODULES "" CACHE INTERNAL "")

function(headmotion_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target headmotion_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(headmotion::${M_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>
      PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${HEADMOTION_WARNINGS})
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
  set(HEADMOTION_ALL_MODULES ${HEADMOTION_ALL_MODULES} ${target} CACHE INTERNAL "")
endfunction()

function(headmotion_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_compile_options(${T_NAME} PRIVATE ${HEADMOTION_TEST_WARNINGS})
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} headmotion_test_support GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
      HEADMOTION_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
      HEADMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      HEADMOTION_DEFAULT_DB_FILE="${HEADMOTION_DEFAULT_DB_FILE}")
  # One CTest test per executable, running all of its cases in one process: a suite fixture
  # (a corpus evaluated leave-one-out, a database built from real takes) is built once per run,
  # nothing runs at build time, and a run starts one process per executable instead of one
  # per case. GoogleTest names every failing case in the output; `ctest -R <executable>` and
  # the executable's own --gtest_filter select finer.
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} --gtest_brief=1)
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
endfunction()
