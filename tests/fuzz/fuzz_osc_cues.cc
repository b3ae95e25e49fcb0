// Fuzzes the OSC cue reader (messages, bundles, addresses, argument types and ranges).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "headmotion/synthesis/osc_cues.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view packet(reinterpret_cast<const char*>(data), size);
  headmotion::Result<std::vector<headmotion::synthesis::Cue>> cues =
      headmotion::synthesis::ParseOscCues(packet, 1.0, "osc://127.0.0.1:9001");
  if (cues) {
    for (const auto& cue : *cues) (void)headmotion::synthesis::SpanOf(cue);
  }
  return 0;
}
