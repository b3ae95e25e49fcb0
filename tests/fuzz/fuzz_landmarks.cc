// Fuzzes the video importer's landmark stream parser (the face tracker's output) and the fit
// that consumes what it parses.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "headmotion/motion/formats/video/video.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto frames = ParseLandmarkStream(text, "fuzz.landmarks");
  if (!frames || frames->empty() || frames->size() > 64) return 0;
  std::vector<double> times;
  for (size_t i = 0; i < frames->size(); ++i) times.push_back(static_cast<double>(i) / 30.0);
  VideoFitOptions options;
  options.image_width = 64;
  options.image_height = 48;
  VideoFitReport report;
  (void)FitLandmarkTrack(*frames, times, 30.0, options, &report);
  return 0;
}
