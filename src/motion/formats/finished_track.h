// Shared by the importer-table entries for the files headmotion writes itself (head-track
// CSV, motion JSON, glTF): they hold a finished head track, so only the frame rate and, for
// glTF, the node can be chosen. Not part of the public API.
#pragma once

#include <optional>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/import.h"

namespace headmotion::motion::internal {

// The frame-rate override (fps, or 1 / frame_time_s), after ValidateImportOptions and after
// refusing the options that do not apply to `what` ("a glTF file"); a head joint only when
// `takes_head`.
Result<std::optional<double>> FinishedTrackRate(const ImportOptions& options,
                                                const std::string& path, const char* what,
                                                bool takes_head);

// The frame count, rate, translation and start time of an imported track; nothing when the
// import failed (InspectMotionFile notes why).
void FillFromTrack(const Result<HeadTrack>& track, InspectReport* report);

}  // namespace headmotion::motion::internal
