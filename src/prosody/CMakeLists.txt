headmotion_module(NAME prosody FUZZED
  SOURCES segmentation.cc features.cc analysis.cc
  PUBLIC_DEPS headmotion::pitch)
