// headmotion motion: face-tracker CSV exports as head tracks.
//
//  - ARKit / Live Link Face: `Timecode,BlendshapeCount,...,HeadYaw,HeadPitch,HeadRoll,...`,
//    one row per tracked frame, head angles in radians, no translation.
//  - OpenFace 2.x FeatureExtraction: `frame, face_id, timestamp, confidence, success, ...,
//    pose_Tx..pose_Tz (mm), pose_Rx..pose_Rz (radians)`; failed or low-confidence frames
//    become gaps.
//
// Both are read through CsvTable (columns by name) and mapped into the canonical head frame
// (see docs/formats/arkit-csv.md and docs/formats/openface-csv.md for the sign conventions):
//
//   Result<HeadTrack> t = ImportOpenFaceCsv("clip.csv", options);        // import.h
//   Result<HeadTrack> u = ParseArkitCsv(text, "take.csv", options);      // from memory
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/import.h"

namespace headmotion::motion {

Result<HeadTrack> ParseArkitCsv(std::string_view text, const std::string& source,
                                const ImportOptions& options);
Result<HeadTrack> ParseOpenFaceCsv(std::string_view text, const std::string& source,
                                   const ImportOptions& options);

// Canonical orientation from Live Link Face's HeadYaw, HeadPitch, HeadRoll (radians).
Eigen::Quaterniond ArkitHeadRotation(double head_yaw, double head_pitch, double head_roll);
// Canonical orientation from OpenFace's pose_Rx, pose_Ry, pose_Rz (radians, camera frame).
Eigen::Quaterniond OpenFaceHeadRotation(double rx, double ry, double rz);

// Seconds of a Live Link Face timecode "HH:MM:SS:FF.fff" (FF.fff = frame and fraction of a
// frame at `timecode_rate`); nullopt if malformed.
struct ArkitTimecode {
  int hours = 0, minutes = 0, seconds = 0;
  double frame = 0.0;  // Frame number plus sub-frame fraction.
  double Seconds(double timecode_rate) const {
    return hours * 3600.0 + minutes * 60.0 + seconds + frame / timecode_rate;
  }
};
std::optional<ArkitTimecode> ParseArkitTimecode(std::string_view text);

// ARKit's 52 blendshape names in the column order of the Live Link Face app's CSV.
extern const std::array<const char*, 52> kArkitBlendshapes;

// The CSV of Epic's Live Link Face app for a head track (`--format livelink-csv`): the
// header row (when `header`), then per valid frame its timecode, BlendShapeCount 61, the 52
// ARKit blendshapes at 0, HeadYaw, HeadPitch, HeadRoll (radians, the inverse of
// ArkitHeadRotation) and the six eye angles at 0. Frames without a sample are left out, as
// the app leaves out frames it did not track. Timecodes count from 0 at start_time_s 0 at
// LiveLinkTimecodeRate(fps) frames per second, sub-frames as thousandths (FF.fff).
Result<std::string> FormatLiveLinkCsv(const HeadTrack& track, bool header = true);
// 24 or 25 for tracks at 24, 48, 25 or 50 fps; 30 (the app's default) otherwise.
int LiveLinkTimecodeRate(double fps);

}  // namespace headmotion::motion
