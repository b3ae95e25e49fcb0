headmotion_module(NAME prosody
  SOURCES segmentation.cc features.cc analysis.cc
  PUBLIC_DEPS headmotion::pitch)
