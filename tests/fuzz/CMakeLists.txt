# libFuzzer targets: every fuzz_*.cc here is one fuzzer over one parser, linked against the
# stage of that parser only. They are part of the sanitizer build (the `asan` preset, clang,
# HEADMOTION_FUZZ), whose stages carry the coverage instrumentation libFuzzer steers by; the
# target headmotion_fuzzers builds these and the stages they need, nothing else, and
# scripts/run-fuzzers.sh runs each briefly.
set(fuzz_stage_fuzz_archive headmotion::archive)
set(fuzz_stage_fuzz_audio headmotion::pitch)
set(fuzz_stage_fuzz_bvh headmotion::motion)
set(fuzz_stage_fuzz_c3d headmotion::motion)
set(fuzz_stage_fuzz_cues headmotion::synthesis)
set(fuzz_stage_fuzz_database headmotion::database)
set(fuzz_stage_fuzz_face_csv headmotion::motion)
set(fuzz_stage_fuzz_gltf headmotion::motion)
set(fuzz_stage_fuzz_landmarks headmotion::motion)
set(fuzz_stage_fuzz_manifest headmotion::corpus)
set(fuzz_stage_fuzz_motion_json headmotion::motion)
set(fuzz_stage_fuzz_npy headmotion::motion)
set(fuzz_stage_fuzz_osc_cues headmotion::synthesis)

add_custom_target(headmotion_fuzzers)
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cc)
foreach(fuzz_source ${fuzz_sources})
  get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
  if(NOT DEFINED fuzz_stage_${fuzz_name})
    message(FATAL_ERROR "tests/fuzz/${fuzz_name}.cc: name the stage it links in tests/fuzz/CMakeLists.txt")
  endif()
  add_executable(${fuzz_name} ${fuzz_source})
  target_link_libraries(${fuzz_name} PRIVATE ${fuzz_stage_${fuzz_name}})
  target_include_directories(${fuzz_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(headmotion_fuzzers ${fuzz_name})
endforeach()
