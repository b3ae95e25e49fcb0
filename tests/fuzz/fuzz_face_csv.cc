// Fuzzes the CSV readers: the table reader with the ARKit / OpenFace importers on top of it,
// and the head-track CSV reader.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "headmotion/motion/formats/face_csv/csv_table.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)ParseCsv(text, "fuzz.csv");
  ImportOptions options;
  (void)ParseArkitCsv(text, "fuzz.csv", options);
  (void)ParseOpenFaceCsv(text, "fuzz.csv", options);
  options.fps = 60;
  (void)ParseArkitCsv(text, "fuzz.csv", options);
  (void)ParseOpenFaceCsv(text, "fuzz.csv", options);
  (void)ParseHeadTrackCsv(text, "fuzz.csv");
  HeadTrackCsvReadOptions head_options;
  head_options.fps = 60;
  (void)ParseHeadTrackCsv(text, "fuzz.csv", head_options);
  return 0;
}
