# Helpers that give every stage the same shape:
#   headmotion_module(NAME <stage> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...]
#                     [PRECOMPILE <header> ...] [FUZZED])
#     -> static library headmotion_<stage>, alias headmotion::<stage>; PRECOMPILE names the
#        heavy third-party headers most of its files include, precompiled once for the stage
#        with the standard headers of HEADMOTION_PCH_STD (worth it from about four files on);
#        FUZZED marks a stage that a libFuzzer target of tests/fuzz reaches (a parser or what
#        a parser calls), which then carries the fuzzers' coverage instrumentation
#   headmotion_test(NAME <name> SOURCES ... [DEPS ...] [LABELS ...])
#     -> GoogleTest executable registered with CTest as one test (docs/testing.md)
#   headmotion_unity(<target>)
#     -> compiles the target as unity units when HEADMOTION_UNITY is on

set(HEADMOTION_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict, -Wstringop-overflow/-overread and -Warray-bounds positives in
  # libstdc++'s std::string at -O3 (GCC PR 105329, 105651); files built with a precompiled
  # header get them too.
  list(APPEND HEADMOTION_WARNINGS -Wno-restrict -Wno-stringop-overflow -Wno-stringop-overread
       -Wno-array-bounds)
endif()
# Tests and benchmarks keep the main warnings but not the numeric-conversion ones, which
# fire on every literal comparison in test code.
set(HEADMOTION_TEST_WARNINGS -Wall -Wextra -Wpedantic -Wno-sign-compare)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND HEADMOTION_TEST_WARNINGS -Wno-restrict -Wno-stringop-overflow -Wno-stringop-overread
       -Wno-array-bounds)
endif()
if(HEADMOTION_WERROR)
  list(APPEND HEADMOTION_WARNINGS -Werror)
  list(APPEND HEADMOTION_TEST_WARNINGS -Werror)
endif()

if(HEADMOTION_FUZZ AND NOT HEADMOTION_SANITIZE)
  message(FATAL_ERROR "headmotion: HEADMOTION_FUZZ needs HEADMOTION_SANITIZE (the asan preset sets both)")
endif()
if(HEADMOTION_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "headmotion: the libFuzzer targets (HEADMOTION_FUZZ) need clang")
endif()
# lld links the same executables as ld.bfd, several times faster (the sanitizer build's tests
# with their line tables above all); used when the compiler driver can run it.
option(HEADMOTION_LLD "Link with lld when it is installed" ON)
if(HEADMOTION_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld HEADMOTION_HAVE_LLD)
  if(HEADMOTION_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

if(HEADMOTION_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# With the fuzzers in the same build, the stages the fuzzers reach (FUZZED in
# headmotion_module below) carry libFuzzer's coverage instrumentation, so that one sanitizer
# build serves the tests and the fuzzers. The later stages (synthesis, evaluation, render,
# live), the test and the CLI code are left uninstrumented: the instrumentation's callbacks on
# every branch and comparison would slow their tests for coverage no fuzzer steers by.
set(HEADMOTION_FUZZ_COVERAGE $<$<BOOL:${HEADMOTION_FUZZ}>:-fsanitize=fuzzer-no-link>)

# Precompiled headers: Eigen, nlohmann/json, GoogleTest and CLI11 take 1-3 s to parse in every
# file that includes them, often more than the file's own code; each target that has many such
# files parses them once (a stage's PRECOMPILE list, the CLI, the tests' shared header below).
# Off: every file parses its own includes, which shows a missing #include that the
# precompiled header would hide.
option(HEADMOTION_PCH "Precompile the heavy headers shared by a target's files" ON)
set(HEADMOTION_PCH_STD <algorithm> <cmath> <cstdint> <cstring> <filesystem> <functional> <map>
    <memory> <optional> <string> <string_view> <vector>)

# Unity builds: each stage, the CLI and each stage's test executable are compiled as a few
# large translation units instead of one per file, so that the template code its files share (nlohmann/json, Eigen, CLI11, the
# standard library) is instantiated and optimised once per unit rather than once per file.
# Names private to a file (anonymous namespaces) must therefore be unique within its stage.
# Off: one unit per file, the faster choice when editing one file at a time.
option(HEADMOTION_UNITY "Compile each stage and the CLI as a few merged translation units" ON)
set(HEADMOTION_UNITY_BATCH 16 CACHE STRING "Source files per merged translation unit")

function(headmotion_unity target)
  if(HEADMOTION_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON
                          UNITY_BUILD_BATCH_SIZE ${HEADMOTION_UNITY_BATCH})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC's check for a header's class holding a type of the including file's anonymous
      # namespace fires on every such class of a .cc file merged into a unit.
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
endfunction()

set(HEADMOTION_ALL_MODULES "" CACHE INTERNAL "")

function(headmotion_module)
  cmake_parse_arguments(M "FUZZED" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;PRECOMPILE" ${ARGN})
  set(target headmotion_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(headmotion::${M_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>
      PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${HEADMOTION_WARNINGS})
  if(M_FUZZED)
    target_compile_options(${target} PRIVATE ${HEADMOTION_FUZZ_COVERAGE})
  endif()
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
  headmotion_unity(${target})
  if(HEADMOTION_PCH AND M_PRECOMPILE)
    target_precompile_headers(${target} PRIVATE ${HEADMOTION_PCH_STD} ${M_PRECOMPILE})
  endif()
  set(HEADMOTION_ALL_MODULES ${HEADMOTION_ALL_MODULES} ${target} CACHE INTERNAL "")
endfunction()

# The tests' shared precompiled header: every test executable is built with the same options,
# so they all reuse one precompiled GoogleTest, Eigen, nlohmann/json and standard library.
# Test code itself is compiled at -O1 in the release build: the library under test keeps -O3,
# and the tests' GoogleTest macros and fixtures build about 40 % faster than at -O3. In the
# sanitizer build the test code is compiled without the sanitizers' instrumentation (the
# stages, the CLI and the C API keep it, and the sanitizers' runtime is linked, so every
# allocation, and every access the library makes, is checked): clang spends most of its time
# on test code optimising the instrumented GoogleTest macros (a stage's test unit: 49 s of CPU
# instrumented, about 25 s not), and at -O0 instead the tests' own Eigen and loop code runs
# five times slower.
if(HEADMOTION_SANITIZE)
  set(HEADMOTION_TEST_OPTIMIZE -fno-sanitize=address,undefined)
else()
  set(HEADMOTION_TEST_OPTIMIZE $<$<CONFIG:Release>:-O1>)
endif()

function(headmotion_test_flags target)
  target_compile_options(${target} PRIVATE ${HEADMOTION_TEST_WARNINGS} ${HEADMOTION_TEST_OPTIMIZE})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${target} PRIVATE
      HEADMOTION_SHARED_DIR="${HEADMOTION_SHARED_DIR}"
      HEADMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      HEADMOTION_DEFAULT_DB_FILE="${HEADMOTION_DEFAULT_DB_FILE}")
endfunction()

function(headmotion_test_pch)
  if(NOT HEADMOTION_PCH)
    return()
  endif()
  # An executable like the tests, so that it is compiled as they are (-fPIE, not a library's
  # -fPIC); it does nothing but carry the header.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/headmotion_test_pch.cc
       "// Carries the tests' precompiled header.\nint main() { return 0; }\n")
  add_executable(headmotion_test_pch ${CMAKE_CURRENT_BINARY_DIR}/headmotion_test_pch.cc)
  headmotion_test_flags(headmotion_test_pch)
  target_link_libraries(headmotion_test_pch PRIVATE GTest::gtest Eigen3::Eigen
                        nlohmann_json::nlohmann_json)
  target_precompile_headers(headmotion_test_pch PRIVATE ${HEADMOTION_PCH_STD} <gtest/gtest.h>
                            <Eigen/Geometry> <nlohmann/json.hpp>)
endfunction()

function(headmotion_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  headmotion_test_flags(${T_NAME})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} headmotion_test_support GTest::gtest_main
                        Eigen3::Eigen nlohmann_json::nlohmann_json)
  if(TARGET headmotion_test_pch)
    target_precompile_headers(${T_NAME} REUSE_FROM headmotion_test_pch)
  endif()
  # One CTest test per executable, running all of its cases in one process: a suite fixture
  # (a corpus evaluated leave-one-out, a database built from real takes) is built once per run,
  # nothing runs at build time, and a run starts one process per executable instead of one
  # per case. GoogleTest names every failing case in the output; `ctest -R <executable>` and
  # the executable's own --gtest_filter select finer.
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} --gtest_brief=1)
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
endfunction()
