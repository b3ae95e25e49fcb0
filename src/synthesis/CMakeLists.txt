headmotion_module(NAME synthesis
  SOURCES params.cc direction.cc matching.cc path.cc join.cc synthesize.cc synthesize_file.cc stream.cc
  PUBLIC_DEPS headmotion::database
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
