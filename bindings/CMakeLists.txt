# Embedding headmotion: a C API in a shared library (bindings/c) and a Python module
# (bindings/python), both over the C++ library through one shared layer (bindings/common), so
# that they call what the CLI calls and give its results bit for bit.
include(GNUInstallDirs)

# The layer both bindings share (internal: linked into the shared library and the module).
add_library(headmotion_bindings STATIC common/embed.cc)
target_include_directories(headmotion_bindings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_options(headmotion_bindings PRIVATE ${HEADMOTION_WARNINGS})
target_link_libraries(headmotion_bindings PUBLIC headmotion::synthesis headmotion::motion
                      headmotion::pitch headmotion::corpus PRIVATE ${CMAKE_DL_LIBS})

if(HEADMOTION_C_API)
  add_subdirectory(c)
endif()
if(HEADMOTION_BUILD_PYTHON)
  add_subdirectory(python)
endif()
