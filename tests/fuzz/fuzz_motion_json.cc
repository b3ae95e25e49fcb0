// libFuzzer target for the motion JSON reader: parse, and for parsed input write it again
// (which must read back with the same frame count).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "headmotion/motion/formats/motion_json/motion_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  std::string text(size, '\0');
  if (size > 0) __builtin_memcpy(text.data(), data, size);
  headmotion::Result<HeadTrack> track = ParseMotionJson(text, "fuzz.json");
  if (!track.ok()) {
    if (track.error().location.empty()) std::abort();  // Every error names a field or a line.
    return 0;
  }
  if (!Validate(*track).ok()) std::abort();
  headmotion::Result<std::string> written = FormatMotionJson(*track);
  if (!written.ok()) std::abort();
  headmotion::Result<HeadTrack> again = ParseMotionJson(*written, "fuzz-again.json");
  if (!again.ok() || again->size() != track->size()) std::abort();
  return 0;
}
