headmotion_module(NAME pitch FUZZED
  SOURCES params.cc tracker.cc autocorrelation.cc frame_kernels.cc path_finder.cc pitch_io.cc stream.cc
  PUBLIC_DEPS headmotion::audio
  PRIVATE_DEPS PkgConfig::KISSFFT nlohmann_json::nlohmann_json)
