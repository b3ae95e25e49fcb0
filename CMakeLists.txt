cmake_minimum_required(VERSION 3.25)
project(headmotion VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Natural head motion for talking characters from speech audio")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(HEADMOTION_WERROR "Treat compiler warnings as errors" OFF)
option(HEADMOTION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEADMOTION_TESTS "Build the test suite" ON)
option(HEADMOTION_BENCHMARKS "Build the benchmarks" ON)
option(HEADMOTION_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(HEADMOTION_C_API "Build the C API, the shared library libheadmotion_c" ON)
set(HEADMOTION_PYTHON "AUTO" CACHE STRING
    "Build the Python module: ON (pybind11 and the Python headers required), AUTO (when found), OFF")
set_property(CACHE HEADMOTION_PYTHON PROPERTY STRINGS ON AUTO OFF)
set(HEADMOTION_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Reference data folder (corpus, pitch references, C3D captures)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HeadmotionTargets)
include(HeadmotionDependencies)

add_subdirectory(src)
add_subdirectory(apps/headmotion)
add_subdirectory(bindings)
add_subdirectory(integrations/blender)
if(HEADMOTION_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEADMOTION_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(HEADMOTION_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(HeadmotionInstall)
