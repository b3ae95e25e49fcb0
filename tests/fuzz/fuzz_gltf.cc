// libFuzzer target for the glTF / GLB head-track reader (tinygltf underneath): parse from
// memory (no external files), and for parsed input write .glb and read it back.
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
