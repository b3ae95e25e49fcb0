headmotion_module(NAME synthesis
  SOURCES params.cc direction.cc cues.cc matching.cc path.cc join.cc level.cc synthesize.cc
          synthesize_file.cc stream.cc
  PUBLIC_DEPS headmotion::database
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
# The cue reader is a parser (tests/fuzz/fuzz_cues.cc): its file alone carries the fuzzers'
# coverage instrumentation, the rest of the stage stays uninstrumented (HeadmotionTargets.cmake);
# it is compiled on its own, without the stage's precompiled header (built without it).
if(HEADMOTION_FUZZ)
  set_source_files_properties(cues.cc PROPERTIES COMPILE_OPTIONS "${HEADMOTION_FUZZ_COVERAGE}"
                              SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON)
endif()
