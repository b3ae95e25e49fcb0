// Fuzzes the CSV table reader and the ARKit / OpenFace importers on top of it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "headmotion/motion/formats/face_csv/csv_table.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"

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
  return 0;
}
