headmotion_module(NAME core
  SOURCES result.cc atomic_file.cc text.cc parallel.cc
  PUBLIC_DEPS Threads::Threads)
