// libFuzzer target for the glTF / GLB head-track reader (tinygltf underneath): parse from
// memory (no external files), and for parsed input write .glb and read it back; the same bytes
// as a target rig (ParseGltfRig), retargeted onto and written.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "headmotion/motion/formats/gltf/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  std::string bytes(size, '\0');
  if (size > 0) __builtin_memcpy(bytes.data(), data, size);
  headmotion::Result<HeadTrack> track = ParseGltfHeadTrack(bytes, "fuzz.glb");
  (void)SummarizeGltf(bytes, "fuzz.glb");
  // The same bytes as a target rig: nodes with any rest transforms, retargeted and written.
  headmotion::Result<Rig> rig = ParseGltfRig(bytes, "fuzz.glb");
  if (!rig.ok() && rig.error().location.empty()) std::abort();
  if (rig.ok()) {
    headmotion::Result<RetargetSetup> setup = ResolveRetarget(*rig, {});
    if (setup.ok()) {
      HeadTrack still;
      still.fps = 30.0;
      still.rotations = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(0.9, 0.1, 0.3, 0.3)};
      still.rotations[1].normalize();
      headmotion::Result<std::string> on_rig =
          FormatGltfRigMotion(still, *rig, *setup, ExportOptions{}, /*binary=*/true);
      if (!on_rig.ok()) std::abort();
    }
  }
  if (!track.ok()) {
    if (track.error().location.empty()) std::abort();  // Every error names where.
    return 0;
  }
  if (!Validate(*track).ok()) std::abort();
  ExportOptions options;
  options.gltf_mesh = false;
  headmotion::Result<std::string> glb = FormatGltf(*track, options, /*binary=*/true);
  // 32-bit keyframe times can merge frames of extreme timelines; anything else must write.
  if (!glb.ok()) {
    if (glb.error().code != headmotion::ErrorCode::kData) std::abort();
    return 0;
  }
  headmotion::Result<HeadTrack> again = ParseGltfHeadTrack(*glb, "fuzz-again.glb");
  if (!again.ok() || again->size() != track->size()) std::abort();
  return 0;
}
