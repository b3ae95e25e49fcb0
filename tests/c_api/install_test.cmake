# The C API as a program outside the project uses it (run by CTest as c_api_install_test,
# cmake -P): the build installed into an empty prefix (the library, its header, the
# pkg-config file, the built-in database under share/headmotion, the CLI's manual page and
# bash completion), the C example of
# docs/embedding.md compiled as strict C11 with the flags pkg-config gives, then run on a real
# recording with no HEADMOTION_DB, so that the installed library finds its database itself.
# Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, C_COMPILER, AUDIO.
cmake_minimum_required(VERSION 3.25)
if(NOT EXISTS "${AUDIO}")
  message("SKIP: ${AUDIO} is absent")
  return()
endif()
find_program(PKG_CONFIG pkg-config REQUIRED)
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "${command} failed (${result}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

foreach(component Unspecified c_api)
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component ${component})
endforeach()

# The first ```c block of docs/embedding.md.
file(READ ${SOURCE_DIR}/docs/embedding.md doc)
string(FIND "${doc}" "```c\n" begin)
if(begin LESS 0)
  message(FATAL_ERROR "docs/embedding.md has no ```c block")
endif()
math(EXPR begin "${begin} + 5")
string(SUBSTRING "${doc}" ${begin} -1 rest)
string(FIND "${rest}" "```" end)
string(SUBSTRING "${rest}" 0 ${end} example)
file(WRITE ${WORK_DIR}/example.c "${example}")

file(GLOB pc_dirs ${prefix}/lib*/pkgconfig ${prefix}/lib/*/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "${pc_dirs}")
run(${PKG_CONFIG} --define-prefix --cflags --libs headmotion-c)
string(STRIP "${run_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run(${C_COMPILER} -std=c11 -Wall -Wextra -pedantic -Werror ${WORK_DIR}/example.c ${flags}
    -o ${WORK_DIR}/example)

file(GLOB libraries ${prefix}/lib*/libheadmotion_c.so.* ${prefix}/lib/*/libheadmotion_c.so.*)
list(GET libraries 0 library)
get_filename_component(library_dir ${library} DIRECTORY)
set(ENV{LD_LIBRARY_PATH} ${library_dir})
set(ENV{HEADMOTION_DB} "")
run(${WORK_DIR}/example ${AUDIO} ${WORK_DIR}/speech.bvh)
if(NOT EXISTS ${WORK_DIR}/speech.bvh)
  message(FATAL_ERROR "the example wrote no ${WORK_DIR}/speech.bvh:\n${run_output}")
endif()
file(READ ${WORK_DIR}/speech.bvh bvh LIMIT 200)
if(NOT bvh MATCHES "^HIERARCHY")
  message(FATAL_ERROR "${WORK_DIR}/speech.bvh is not a BVH file")
endif()
# The CLI's manual page and bash completion are installed with it, and are its own.
foreach(file share/man/man1/headmotion.1 share/bash-completion/completions/headmotion)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "cmake --install wrote no ${prefix}/${file}")
  endif()
endforeach()
file(READ ${prefix}/share/man/man1/headmotion.1 man)
if(NOT man MATCHES "\\.TH HEADMOTION 1" OR NOT man MATCHES "headmotion synth")
  message(FATAL_ERROR "${prefix}/share/man/man1/headmotion.1 is not the headmotion manual page")
endif()
file(READ ${prefix}/share/bash-completion/completions/headmotion completion)
if(NOT completion MATCHES "complete -o bashdefault -o default -F _headmotion headmotion")
  message(FATAL_ERROR "${prefix}/share/bash-completion/completions/headmotion is no completion")
endif()
message(STATUS "installed C API: example built with `pkg-config headmotion-c` and run:\n"
               "${run_output}")
file(REMOVE_RECURSE ${WORK_DIR})
