# Sources are globbed so that each importer lives in its own files.
file(GLOB_RECURSE HEADMOTION_MOTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(HEADMOTION_MOTION_SOURCES)
  headmotion_module(NAME motion FUZZED
    SOURCES ${HEADMOTION_MOTION_SOURCES}
    PUBLIC_DEPS headmotion::core Eigen3::Eigen
    PRIVATE_DEPS PkgConfig::ZLIB nlohmann_json::nlohmann_json
    PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
  target_include_directories(headmotion_motion SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
  # tinygltf's implementation is configured by macros (tinygltf.h): its own unit.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/formats/gltf/tinygltf_impl.cc
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# The video importer's face tracker (facemesh/track.mjs and its npm packages), run from the
# source tree; HEADMOTION_FACEMESH_DIR in the environment overrides it.
target_compile_definitions(headmotion_motion PRIVATE
    HEADMOTION_FACEMESH_DIR="${PROJECT_SOURCE_DIR}/facemesh")
headmotion_system_library(headmotion_motion MATIO SONAME)
headmotion_system_library(headmotion_motion LIBZIP SONAME)
