// ImportMotionJson / InspectMotionJson: the motion JSON entries of the importer table in
// import.h.
#include "headmotion/motion/import.h"

#include <nlohmann/json.hpp>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "motion/formats/finished_track.h"
#include "motion/quote.h"

namespace headmotion::motion {

Result<HeadTrack> ImportMotionJson(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps =
      internal::FinishedTrackRate(options, path, "a motion JSON file", false);
  if (!fps) return fps.error();
  MotionJsonReadOptions read;
  read.fps = *fps;
  return ReadMotionJson(path, read);
}

Result<InspectReport> InspectMotionJson(const std::string& path, const ImportOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  InspectReport report;
  report.format = "motion-json";
  Result<HeadTrack> track = ImportMotionJson(path, options);
  // A file that is not JSON at all: the parser's located error says where. Valid JSON that
  // is not a head track still lists its items.
  headmotion::internal::JsonParseOptions json_options;
  json_options.refuse_duplicate_keys = true;
  Result<nlohmann::json> root = headmotion::internal::ParseJson(*text, path, json_options);
  if (!root) return root.error();
  if (root->is_object()) {
    for (const auto& [key, value] : root->items()) {
      report.items.push_back(key);
      if (key == "quaternions_wxyz" || key == "euler_deg") report.head_items.push_back(key);
    }
    if (root->contains("joint") && (*root)["joint"].is_string()) {
      report.notes.push_back("joint " +
                             internal::PrintableToken((*root)["joint"].get<std::string>()));
    }
  }
  internal::FillFromTrack(track, &report);
  return report;
}

}  // namespace headmotion::motion
