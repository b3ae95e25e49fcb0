# The Python package headmotion: the pybind11 extension module _headmotion (module.cc) and the
# pure-Python package around it (headmotion/: __init__.py with the documented API, the type
# stubs __init__.pyi, py.typed). The build tree holds a package ready to import:
#   PYTHONPATH=build/release/bindings/python python3 -c "import headmotion"
# and `cmake --install build/release --component python` (`make python`) installs it for the
# interpreter it was built with (Python3_EXECUTABLE, by default the system /usr/bin/python3).
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/headmotion)
set(HEADMOTION_PYTHON_PACKAGE_PARENT ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL
    "The folder holding the built package (PYTHONPATH of the tests)")

pybind11_add_module(headmotion_python MODULE NO_EXTRAS module.cc)
set_target_properties(headmotion_python PROPERTIES
    OUTPUT_NAME _headmotion
    LIBRARY_OUTPUT_DIRECTORY ${package_dir}
    LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/module.map)
# GCC's -Wnull-dereference reports pybind11's own inlined NumPy accessors (dtype::kind on an
# array it has just checked), not this code: off for the module only.
target_compile_options(headmotion_python PRIVATE ${HEADMOTION_WARNINGS} -Wno-null-dereference)
target_compile_definitions(headmotion_python PRIVATE HEADMOTION_VERSION="${PROJECT_VERSION}")
target_link_libraries(headmotion_python PRIVATE headmotion_bindings)
target_link_options(headmotion_python PRIVATE
    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/module.map")

# The pure-Python files, copied beside the module whenever they change.
set(package_files __init__.py __init__.pyi py.typed)
set(copied)
foreach(f ${package_files})
  add_custom_command(OUTPUT ${package_dir}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different
                             ${CMAKE_CURRENT_SOURCE_DIR}/headmotion/${f} ${package_dir}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/headmotion/${f} VERBATIM)
  list(APPEND copied ${package_dir}/${f})
endforeach()
add_custom_target(headmotion_python_package ALL DEPENDS ${copied})
add_dependencies(headmotion_python headmotion_python_package)

# The built-in database beside the module, where Database.default() looks first; installed
# into the package folder.
if(TARGET headmotion_default_db)
  file(MAKE_DIRECTORY ${package_dir})
  file(CREATE_LINK "${HEADMOTION_DEFAULT_DB_FILE}" "${package_dir}/default.hmdb" SYMBOLIC)
  add_dependencies(headmotion_python headmotion_default_db)
endif()

execute_process(
    COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_paths()['platlib'])"
    OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE platlib_result)
if(NOT platlib_result EQUAL 0 OR platlib STREQUAL "")
  set(platlib "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages")
endif()
set(HEADMOTION_PYTHON_INSTALL_DIR "${platlib}" CACHE PATH
    "Where the python install component puts the headmotion package (default: the platlib of Python3_EXECUTABLE)")
# Only `cmake --install ... --component python` installs it: the interpreter's folder lies
# outside the install prefix, which a plain `cmake --install --prefix DIR` must not leave.
install(TARGETS headmotion_python LIBRARY DESTINATION ${HEADMOTION_PYTHON_INSTALL_DIR}/headmotion
        COMPONENT python EXCLUDE_FROM_ALL)
foreach(f ${package_files})
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/headmotion/${f}
          DESTINATION ${HEADMOTION_PYTHON_INSTALL_DIR}/headmotion COMPONENT python EXCLUDE_FROM_ALL)
endforeach()
if(TARGET headmotion_default_db)
  install(FILES "${HEADMOTION_DEFAULT_DB_FILE}"
          DESTINATION ${HEADMOTION_PYTHON_INSTALL_DIR}/headmotion COMPONENT python EXCLUDE_FROM_ALL)
endif()
