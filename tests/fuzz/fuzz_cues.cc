// Fuzzes the cue reader (JSON, CSV and JSON lines; fields, kinds, ranges) and the checks of
// a cue list against an audio length.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "headmotion/synthesis/cues.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  headmotion::Result<headmotion::synthesis::CueList> cues =
      headmotion::synthesis::ParseCues(text, "/cues.json");
  if (cues) {
    (void)headmotion::synthesis::CheckCues(*cues, 30.0);
    for (const auto& cue : cues->cues) (void)headmotion::synthesis::SpanOf(cue);
  }
  (void)headmotion::synthesis::ParseCueLine(text, 1, "/cues.jsonl");
  return 0;
}
