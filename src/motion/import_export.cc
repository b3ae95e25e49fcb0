// The importer-table entries for the files headmotion writes: head-track CSV, motion JSON
// and glTF (export.h). They hold a finished head track, so only the frame rate and, for glTF,
// the node can be chosen.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "headmotion/motion/import.h"

namespace headmotion::motion {
namespace {

// The frame-rate override, after refusing the options that do not apply.
Result<std::optional<double>> CheckOptions(const ImportOptions& options, const std::string& path,
                                           const char* what, bool takes_head) {
  auto refuse = [&](const std::string& option, const std::string& why) {
    return MakeError(ErrorCode::kInvalidArgument, path, "option " + option,
                     std::string(what) + " " + why);
  };
  if (!options.markers.empty()) {
    return refuse("markers", "takes no head markers (they apply to C3D captures)");
  }
  if (!options.reference.empty()) {
    return refuse("reference",
                  "already holds the head orientation relative to its parent joint; a "
                  "reference joint cannot be chosen");
  }
  if (!options.head.empty() && !takes_head) {
    return refuse("head", "holds one head track; a head joint applies to BVH, SMPL-X and glTF");
  }
  std::optional<double> fps = options.fps;
  if (options.frame_time_s) {
    if (!(*options.frame_time_s > 0.0) || !std::isfinite(*options.frame_time_s)) {
      return refuse("frame_time", "needs a positive frame time");
    }
    const double from_time = 1.0 / *options.frame_time_s;
    if (fps && std::abs(*fps - from_time) > 1e-6 * from_time) {
      return refuse("fps", "was given a frame time and a frame rate that disagree: give one");
    }
    fps = from_time;
  }
  if (fps && (!(*fps > 0.0) || !std::isfinite(*fps))) return refuse("fps", "needs a positive rate");
  return fps;
}

void FillFromTrack(const Result<HeadTrack>& track, InspectReport* report) {
  if (!track) return;  // InspectMotionFile notes why the import fails.
  report->frames = track->size();
  report->fps = track->fps;
  if (track->has_translation()) report->notes.push_back("holds head translation (metres)");
  if (track->start_time_s != 0.0) {
    report->notes.push_back("starts at " + FormatDouble(track->start_time_s, 6) + " s");
  }
}

}  // namespace

Result<HeadTrack> ImportHeadTrackCsv(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps = CheckOptions(options, path, "a head-track CSV", false);
  if (!fps) return fps.error();
  HeadTrackCsvReadOptions read;
  read.fps = *fps;
  return ReadHeadTrackCsv(path, read);
}

Result<HeadTrack> ImportMotionJson(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps = CheckOptions(options, path, "a motion JSON file", false);
  if (!fps) return fps.error();
  MotionJsonReadOptions read;
  read.fps = *fps;
  return ReadMotionJson(path, read);
}

Result<HeadTrack> ImportGltf(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps = CheckOptions(options, path, "a glTF file", true);
  if (!fps) return fps.error();
  GltfReadOptions read;
  read.fps = *fps;
  read.node = options.head;
  return ReadGltfHeadTrack(path, read);
}

Result<InspectReport> InspectHeadTrackCsv(const std::string& path, const ImportOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  InspectReport report;
  report.format = "head-track-csv";
  std::string_view header(*text);
  if (header.substr(0, 3) == "\xEF\xBB\xBF") header.remove_prefix(3);
  header = Trim(header.substr(0, header.find('\n')));
  for (std::string_view column : Split(header, ',')) {
    report.items.emplace_back(Trim(column));
    if (report.items.back().size() == 2 && report.items.back()[0] == 'q') {
      report.head_items.push_back(report.items.back());
    }
  }
  FillFromTrack(ImportHeadTrackCsv(path, options), &report);
  return report;
}

Result<InspectReport> InspectMotionJson(const std::string& path, const ImportOptions& options) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  InspectReport report;
  report.format = "motion-json";
  Result<HeadTrack> track = ImportMotionJson(path, options);
  // A file that is not JSON at all: the parser's located error says where. Valid JSON that
  // is not a head track still lists its items.
  Result<nlohmann::json> root = headmotion::internal::ParseJson(*text, path);
  if (!root) return root.error();
  if (root->is_object()) {
    for (const auto& [key, value] : root->items()) {
      report.items.push_back(key);
      if (key == "quaternions_wxyz" || key == "euler_deg") report.head_items.push_back(key);
    }
    if (root->contains("joint") && (*root)["joint"].is_string()) {
      report.notes.push_back("joint " + (*root)["joint"].get<std::string>());
    }
  }
  FillFromTrack(track, &report);
  return report;
}

Result<InspectReport> InspectGltf(const std::string& path, const ImportOptions& options) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  std::string folder = std::filesystem::path(path).parent_path().string();
  Result<GltfSummary> summary = SummarizeGltf(*bytes, path, folder.empty() ? "." : folder);
  if (!summary) return summary.error();
  InspectReport report;
  report.format = "gltf";
  report.items = summary->nodes;
  report.head_items = summary->rotated_nodes;
  report.notes.push_back(
      std::string(summary->binary ? "binary .glb" : "text .gltf") + ", " +
      std::to_string(summary->animations.size()) + " animation" +
      (summary->animations.size() == 1 ? "" : "s") +
      (summary->animations.empty()
           ? std::string()
           : ": " + summary->animations.front() + (summary->animations.size() > 1 ? ", ..." : "")));
  FillFromTrack(ImportGltf(path, options), &report);
  return report;
}

}  // namespace headmotion::motion
