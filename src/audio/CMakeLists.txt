headmotion_module(NAME audio FUZZED
  SOURCES decode.cc
  PUBLIC_DEPS headmotion::core
  PRIVATE_DEPS PkgConfig::SNDFILE)
headmotion_system_library(headmotion_audio SOXR SONAME)
