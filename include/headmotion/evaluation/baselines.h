// headmotion evaluation, baselines: the motion of the systems headmotion is compared with
// (docs/evaluation.md), as yaw/pitch/roll angle series on an evaluation timeline.
//   still      - no motion at all;
//   noise      - autoregressive Gaussian noise whose per-axis standard deviation and
//                autocorrelation (hence spectrum) are those of the database's motion;
//   mismatched - recorded motion of another take at a random offset (Chuang & Bregler's
//                "head motion from other sentences");
//   procedural - a nod at each loudness peak plus slow random sway.
//
//   AngleSeries real = AnglesOf(*SampleTimeline(track, t0, 30.0, n));
//   Result<NoiseModel> noise = FitNoiseModel({&db_take_a, &db_take_b}, 8);
//   AngleSeries n1 = NoiseMotion(*noise, real.size(), 30.0, /*seed=*/1);
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::evaluation {

// Head orientation per frame as yaw, pitch, roll (radians; motion/head_track.h) relative to
// the series' mean orientation.
struct AngleSeries {
  double fps = 30.0;
  double start_time_s = 0.0;  // Time of frame 0 on the audio.
  std::vector<Eigen::Vector3d> ypr;
  std::vector<uint8_t> valid;  // 1 = a sample; same size as ypr.

  int64_t size() const { return static_cast<int64_t>(ypr.size()); }
};

// Angles relative to the mean rotation of the valid frames (invalid frames hold zeros).
AngleSeries AnglesOf(const motion::HeadTrack& track);
// Back to a head track (rotations only, with the validity mask).
motion::HeadTrack TrackOf(const AngleSeries& angles);
// Invalid frames take the nearest earlier valid value (the first valid one before it).
AngleSeries HoldGaps(const AngleSeries& angles);

// A per-axis autoregressive model x_t = sum_k a_k x_{t-k} + e_t fitted by the Yule-Walker
// equations to the pooled autocovariance of the database's angle series.
struct NoiseModel {
  double fps = 30.0;
  std::array<std::vector<double>, 3> coefficients;  // a_1 .. a_p per axis.
  std::array<double, 3> std_rad{};                  // Target standard deviation per axis.
};

// Fails without a series of at least 4 * order valid frames, or on order < 1.
Result<NoiseModel> FitNoiseModel(const std::vector<const AngleSeries*>& database, int order);

// Deterministic for a seed: the AR process from Gaussian innovations after a burn-in, scaled
// to the model's std per axis.
AngleSeries NoiseMotion(const NoiseModel& model, int64_t frames, double start_time_s,
                        uint64_t seed);

// A contiguous stretch of one of `others` (chosen by the seed) starting at a random frame,
// wrapping around at its end; gaps held. Fails when `others` has no valid frame.
Result<AngleSeries> MismatchedMotion(const std::vector<const AngleSeries*>& others, int64_t frames,
                                     double start_time_s, uint64_t seed);

struct ProceduralParams {
  double peak_spacing_s = 0.8;        // Loudness peaks at least this far apart.
  double peak_relative_height = 0.6;  // Share of the 90th percentile of the loudness.
  double loudness_range_db = 30.0;    // Loudness = intensity above (max - range), dB.
  double nod_duration_s = 0.4;        // One down-and-back nod, centred on the peak.
  double nod_amplitude = 1.0;         // Times the database's pitch-axis std.
  double sway_time_s = 1.5;           // Time constant of the sway (first-order low pass).
  double sway_amplitude = 0.7;        // Times the database's per-axis std.
};

// `intensity_db` per frame of the evaluation timeline (rate `fps`); `axis_std_rad` the
// database's per-axis angle std.
AngleSeries ProceduralMotion(const std::vector<double>& intensity_db, double fps,
                             double start_time_s, const std::array<double, 3>& axis_std_rad,
                             const ProceduralParams& params, uint64_t seed);

}  // namespace headmotion::evaluation
