headmotion_module(NAME evaluation
  SOURCES metrics.cc baselines.cc evaluate.cc report.cc styles.cc
  PUBLIC_DEPS headmotion::synthesis headmotion::prosody headmotion::motion
  PRIVATE_DEPS headmotion::render nlohmann_json::nlohmann_json
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
headmotion_system_library(headmotion_evaluation CAIRO)
