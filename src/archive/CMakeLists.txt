headmotion_module(NAME archive FUZZED
  SOURCES layout.cc archive_writer.cc archive_reader.cc
  PUBLIC_DEPS headmotion::core
  PRIVATE_DEPS PkgConfig::ZLIB)
