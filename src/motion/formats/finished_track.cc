// The parts the importer entries of head-track CSV, motion JSON and glTF share.
#include "motion/formats/finished_track.h"

#include "headmotion/core/text.h"

namespace headmotion::motion::internal {

Result<std::optional<double>> FinishedTrackRate(const ImportOptions& options,
                                                const std::string& path, const char* what,
                                                bool takes_head) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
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
  return RequestedFrameRate(options);
}

void FillFromTrack(const Result<HeadTrack>& track, InspectReport* report) {
  if (!track) return;
  report->frames = track->size();
  report->fps = track->fps;
  if (track->has_translation()) report->notes.push_back("holds head translation (metres)");
  if (track->start_time_s != 0.0) {
    report->notes.push_back("starts at " + FormatDouble(track->start_time_s, 6) + " s");
  }
}

}  // namespace headmotion::motion::internal
