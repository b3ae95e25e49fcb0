headmotion_module(NAME core FUZZED
  SOURCES result.cc atomic_file.cc system_library.cc file_safety.cc text.cc parallel.cc json_text.cc large_buffer.cc child_process.cc
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
