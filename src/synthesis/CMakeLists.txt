headmotion_module(NAME synthesis
  SOURCES matching.cc path.cc join.cc synthesize.cc
  PUBLIC_DEPS headmotion::database
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
