// headmotion motion: the one internal head-motion track every importer produces.
//
// Canonical head frame (every importer maps its source into it):
//   right-handed, +Y up, the face looks along +Z, +X points to the subject's left.
//   yaw   = rotation about +Y (positive turns the face toward the subject's left),
//   pitch = rotation about +X (positive nods the face down),
//   roll  = rotation about +Z (positive tilts the top of the head toward the subject's right).
//   Composition: R = Ry(yaw) * Rx(pitch) * Rz(roll) (intrinsic Y-X-Z).
//   Mirroring (the database's augmentation) reflects across the sagittal plane x -> -x:
//   yaw, roll and tx change sign; pitch, ty, tz stay.
//
// Typical use:
//   Result<HeadTrack> track = ImportHeadTrack(path, options);   // see import.h
//   HM_RETURN_IF_ERROR(Validate(*track));
//   GapReport gaps = FillGaps(*track, /*max_gap_s=*/0.25);        // long gaps stay gaps
//   Result<HeadTrack> at120 = Resample(*track, 120.0);
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::motion {

struct YawPitchRoll {
  double yaw = 0.0;    // radians
  double pitch = 0.0;  // radians
  double roll = 0.0;   // radians
};

// R = Ry(yaw) * Rx(pitch) * Rz(roll).
Eigen::Quaterniond FromYawPitchRoll(const YawPitchRoll& angles);
YawPitchRoll ToYawPitchRoll(const Eigen::Quaterniond& rotation);

// A run of frames without a valid sample.
struct Gap {
  int64_t first_frame = 0;
  int64_t frame_count = 0;
};

struct HeadTrackInfo {
  std::string source_file;  // The file the track was imported from.
  std::string format;       // "bvh", "c3d", "smplx-npz", "3dmm-mat", "arkit-csv", "openface-csv".
  std::string reference;    // Frame the orientation is relative to: a joint name or "world".
  std::string head;         // Head joint or marker set used.
  std::vector<std::string> notes;  // Warnings met while importing (e.g. frame-count mismatch).
};

// Validity rules (checked by Validate):
//  - fps > 0 and finite; rotations non-empty;
//  - every valid rotation is a unit quaternion (|q| within 1e-6 of 1) with w >= 0 not required;
//  - translations_m is empty or has rotations.size() entries; likewise valid and residual_mm;
//  - all values of valid frames finite.
struct HeadTrack {
  double fps = 0.0;
  double start_time_s = 0.0;                    // Time of frame 0 on the audio timeline.
  std::vector<Eigen::Quaterniond> rotations;    // Head orientation per frame.
  std::vector<Eigen::Vector3d> translations_m;  // Optional head position (metres).
  std::vector<uint8_t> valid;                   // Optional; 0 marks a missing sample (a gap).
  std::vector<float> residual_mm;               // Optional per-frame fit residual (C3D).
  HeadTrackInfo info;

  int64_t size() const { return static_cast<int64_t>(rotations.size()); }
  bool has_translation() const { return !translations_m.empty(); }
  bool is_valid(int64_t i) const { return valid.empty() || valid[i] != 0; }
  double time_s(int64_t i) const { return start_time_s + static_cast<double>(i) / fps; }
  double duration_s() const { return static_cast<double>(rotations.size()) / fps; }
  std::vector<Gap> Gaps() const;
};

Status Validate(const HeadTrack& track);

// Mirrors across the sagittal plane: q = (w, x, y, z) -> (w, x, -y, -z), tx -> -tx.
HeadTrack Mirror(const HeadTrack& track);

struct GapReport {
  std::vector<Gap> filled;     // Gaps bridged by interpolation.
  std::vector<Gap> remaining;  // Gaps longer than the limit: left invalid, never bridged.
};

// Bridges gaps of at most max_gap_s by slerp (and linear translation) between the valid
// neighbours; longer gaps and gaps touching either end stay marked invalid.
GapReport FillGaps(HeadTrack& track, double max_gap_s);

// Resamples to `fps` with quaternion interpolation (slerp between neighbouring frames,
// shortest arc). Invalid frames stay invalid at the new rate. Fails on fps <= 0.
Result<HeadTrack> Resample(const HeadTrack& track, double fps);

// Samples the track at `count` frames of rate `fps` whose first frame lies at `start_time_s`
// on the track's timeline (e.g. the frame centres of a pitch track): slerp between the two
// neighbouring frames. A frame outside the track's span [start, start + (n - 1) / fps], or
// blending an invalid frame, is invalid in the result (which always has a validity mask).
// Fails on fps <= 0 or count < 0.
Result<HeadTrack> SampleTimeline(const HeadTrack& track, double start_time_s, double fps,
                                 int64_t count);

}  // namespace headmotion::motion
