// ImportGltf / InspectGltf: the glTF entries of the importer table in import.h.
#include "headmotion/motion/import.h"

#include <filesystem>

#include "headmotion/core/atomic_file.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "motion/formats/finished_track.h"

namespace headmotion::motion {

Result<HeadTrack> ImportGltf(const std::string& path, const ImportOptions& options) {
  Result<std::optional<double>> fps =
      internal::FinishedTrackRate(options, path, "a glTF file", true);
  if (!fps) return fps.error();
  GltfReadOptions read;
  read.fps = *fps;
  read.node = options.head;
  return ReadGltfHeadTrack(path, read);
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
  internal::FillFromTrack(ImportGltf(path, options), &report);
  return report;
}

}  // namespace headmotion::motion
