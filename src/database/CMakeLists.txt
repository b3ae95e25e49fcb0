headmotion_module(NAME database FUZZED
  SOURCES database.cc sections.cc build.cc summary.cc gestures.cc
  PUBLIC_DEPS headmotion::archive headmotion::prosody headmotion::corpus headmotion::audio
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
target_compile_definitions(headmotion_database PRIVATE HEADMOTION_VERSION="${PROJECT_VERSION}")
