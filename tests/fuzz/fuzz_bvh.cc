// libFuzzer target for the BVH reader: parse, and for parsed input also exercise the writer
// (which must reproduce a parseable file) and the head-track extraction.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "headmotion/motion/formats/bvh/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  std::string text(size, '\0');
  if (size > 0) __builtin_memcpy(text.data(), data, size);
  headmotion::Result<BvhFile> bvh = ParseBvh(text, "fuzz.bvh");
  if (!bvh.ok()) {
    if (bvh.error().location.empty()) std::abort();  // Every syntax error is located.
    return 0;
  }
  if (!CheckBvhFile(*bvh).ok()) std::abort();
  headmotion::Result<std::string> written = FormatBvh(*bvh);
  if (!written.ok()) std::abort();
  headmotion::Result<BvhFile> again = ParseBvh(*written, "fuzz-again.bvh");
  if (!again.ok() || again->joints.size() != bvh->joints.size() ||
      again->frames() != bvh->frames()) {
    std::abort();
  }
  BvhHeadOptions options;
  options.frame_time_s = 0.04;
  headmotion::Result<HeadTrack> track = BvhToHeadTrack(*bvh, options);
  if (track.ok() && !Validate(*track).ok()) std::abort();
  return 0;
}
