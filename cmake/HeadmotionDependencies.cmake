# Every third-party dependency comes from a Debian 12 package (see scripts/packages.txt).
# Nothing is downloaded at configure or build time.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile>=1.1)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-png cairo-svg)
# tinygltf (libtinygltf-dev): only its header is used; the motion module compiles the
# implementation itself (src/motion/formats/gltf/tinygltf.h says why), so the Debian shared
# library and its image dependencies are not linked.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# Live pose senders (src/live): OSC packets through oscpack (liboscpack-dev, MIT), the WebSocket
# server through websocketpp (libwebsocketpp-dev, BSD) on standalone asio (libasio-dev, Boost
# licence); both are header-only except oscpack's small shared library.
find_path(OSCPACK_INCLUDE_DIR oscpack/osc/OscOutboundPacketStream.h REQUIRED)
find_library(OSCPACK_LIBRARY oscpack REQUIRED)
find_package(websocketpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
# Microphone input of `headmotion live --mic` (portaudio19-dev, MIT): linked into the CLI only.
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)

# matio, cairo, PortAudio, libzip and libsoxr are opened at run time, by the code that needs them, instead of
# being linked (src/core/system_library.h says why): only their headers are used at build
# time, and the shared object's SONAME, read from the library found here, is what the code
# opens. headmotion_system_library(<target> <PREFIX>) gives a target the headers (the include
# directories of pkg_check_modules' <PREFIX>) and, with SONAME, the definitions
# HEADMOTION_<PREFIX>_SONAME and HEADMOTION_<PREFIX>_PACKAGE (the Debian package that has it).
function(headmotion_find_system_library prefix name package)
  find_library(HEADMOTION_${prefix}_LIBRARY ${name} HINTS ${${prefix}_LIBRARY_DIRS} REQUIRED)
  execute_process(COMMAND ${CMAKE_OBJDUMP} -p ${HEADMOTION_${prefix}_LIBRARY}
                  OUTPUT_VARIABLE dump RESULT_VARIABLE failed ERROR_QUIET)
  string(REGEX MATCH "SONAME +([^ \n]+)" found "${dump}")
  if(failed OR NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "headmotion: no SONAME in ${HEADMOTION_${prefix}_LIBRARY} (${CMAKE_OBJDUMP} -p)")
  endif()
  set(HEADMOTION_${prefix}_SONAME ${CMAKE_MATCH_1} CACHE INTERNAL "")
  set(HEADMOTION_${prefix}_PACKAGE ${package} CACHE INTERNAL "")
endfunction()
headmotion_find_system_library(MATIO matio libmatio11)
headmotion_find_system_library(CAIRO cairo libcairo2)
headmotion_find_system_library(PORTAUDIO portaudio libportaudio2)
headmotion_find_system_library(LIBZIP zip libzip4)
headmotion_find_system_library(SOXR soxr libsoxr0)
function(headmotion_system_library target prefix)
  cmake_parse_arguments(L "SONAME" "" "" ${ARGN})
  target_include_directories(${target} SYSTEM PRIVATE ${${prefix}_INCLUDE_DIRS})
  if(L_SONAME)
    target_compile_definitions(${target} PRIVATE
        HEADMOTION_${prefix}_SONAME="${HEADMOTION_${prefix}_SONAME}"
        HEADMOTION_${prefix}_PACKAGE="${HEADMOTION_${prefix}_PACKAGE}")
    target_link_libraries(${target} PRIVATE ${CMAKE_DL_LIBS})
  endif()
endfunction()
if(HEADMOTION_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HEADMOTION_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# The Python module (bindings/python): pybind11 (pybind11-dev) for the Python headers of the
# interpreter it is built for (python3-dev), by default the system /usr/bin/python3 that
# `make python` installs into; -DPython3_EXECUTABLE=... chooses another.
set(HEADMOTION_BUILD_PYTHON OFF)
if(NOT HEADMOTION_PYTHON STREQUAL "OFF")
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  set(python_required)
  if(HEADMOTION_PYTHON STREQUAL "ON")
    set(python_required REQUIRED)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module ${python_required})
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG ${python_required})
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(HEADMOTION_BUILD_PYTHON ON)
  else()
    message(STATUS "headmotion: the Python module is not built (pybind11 or the Python headers "
                   "not found; apt-get install pybind11-dev python3-dev)")
  endif()
endif()
