headmotion_module(NAME synthesis
  SOURCES params.cc direction.cc cues.cc coupling.cc matching.cc path.cc join.cc synthesize.cc synthesize_file.cc stream.cc
          osc_cues.cc
  PUBLIC_DEPS headmotion::database
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${OSCPACK_LIBRARY}
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
target_include_directories(headmotion_synthesis SYSTEM PRIVATE ${OSCPACK_INCLUDE_DIR})
# The cue readers are parsers (tests/fuzz/fuzz_cues.cc, fuzz_osc_cues.cc): their files alone
# carry the fuzzers' coverage instrumentation, the rest of the stage stays uninstrumented
# (HeadmotionTargets.cmake); they are compiled on their own, without the stage's precompiled
# header (built without it).
if(HEADMOTION_FUZZ)
  set_source_files_properties(cues.cc osc_cues.cc PROPERTIES
                              COMPILE_OPTIONS "${HEADMOTION_FUZZ_COVERAGE}"
                              SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON)
endif()
