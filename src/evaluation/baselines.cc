#include "headmotion/evaluation/baselines.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "headmotion/core/random.h"
#include "headmotion/evaluation/metrics.h"

namespace headmotion::evaluation {
namespace {

// The report's random systems: SplitMix64 (core/random.h) from a mixed seed.
SplitMix64 Rng(uint64_t seed) {
  return SplitMix64(seed * 0x2545f4914f6cdd1dULL + 0x9e3779b97f4a7c15ULL);
}

Eigen::Quaterniond MeanRotation(const motion::HeadTrack& track) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  Eigen::Quaterniond first = Eigen::Quaterniond::Identity();
  bool have = false;
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) continue;
    Eigen::Quaterniond q = track.rotations[static_cast<size_t>(i)];
    if (!have) {
      first = q;
      have = true;
    }
    if (q.dot(first) < 0.0) q.coeffs() = -q.coeffs();
    sum += q.coeffs();
  }
  if (!have || sum.norm() < 1e-12) return Eigen::Quaterniond::Identity();
  Eigen::Quaterniond mean;
  mean.coeffs() = sum.normalized();
  return mean;
}

}  // namespace

AngleSeries AnglesOf(const motion::HeadTrack& track) {
  AngleSeries out;
  out.fps = track.fps;
  out.start_time_s = track.start_time_s;
  out.ypr.assign(static_cast<size_t>(track.size()), Eigen::Vector3d::Zero());
  out.valid.assign(static_cast<size_t>(track.size()), 0);
  const Eigen::Quaterniond inverse_mean = MeanRotation(track).conjugate();
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) continue;
    const motion::YawPitchRoll a = motion::ToYawPitchRoll(
        (inverse_mean * track.rotations[static_cast<size_t>(i)]).normalized());
    out.ypr[static_cast<size_t>(i)] = {a.yaw, a.pitch, a.roll};
    out.valid[static_cast<size_t>(i)] = 1;
  }
  return out;
}

motion::HeadTrack TrackOf(const AngleSeries& angles) {
  motion::HeadTrack track;
  track.fps = angles.fps;
  track.start_time_s = angles.start_time_s;
  track.info.format = "headmotion-eval";
  track.rotations.reserve(angles.ypr.size());
  for (const Eigen::Vector3d& a : angles.ypr) {
    track.rotations.push_back(motion::FromYawPitchRoll({a.x(), a.y(), a.z()}));
  }
  track.valid = angles.valid;
  return track;
}

AngleSeries HoldGaps(const AngleSeries& angles) {
  AngleSeries out = angles;
  const auto first = std::find(out.valid.begin(), out.valid.end(), uint8_t{1});
  if (first == out.valid.end()) return out;
  Eigen::Vector3d last = out.ypr[static_cast<size_t>(first - out.valid.begin())];
  for (size_t i = 0; i < out.ypr.size(); ++i) {
    if (out.valid[i] != 0) {
      last = out.ypr[i];
    } else {
      out.ypr[i] = last;
      out.valid[i] = 1;
    }
  }
  return out;
}

Result<NoiseModel> FitNoiseModel(const std::vector<const AngleSeries*>& database, int order) {
  if (order < 1) return MakeError(ErrorCode::kInvalidArgument, "noise model order must be >= 1");
  const auto p = static_cast<size_t>(order);
  NoiseModel model;
  std::array<std::vector<double>, 3> autocov;
  for (auto& a : autocov) a.assign(p + 1, 0.0);
  double frames = 0.0;
  for (const AngleSeries* series : database) {
    const AngleSeries held = HoldGaps(*series);
    if (held.size() < static_cast<int64_t>(4 * p) || held.valid.empty() || held.valid[0] == 0) {
      continue;
    }
    model.fps = held.fps;
    const size_t n = held.ypr.size();
    for (int axis = 0; axis < 3; ++axis) {
      double mean = 0.0;
      for (const auto& v : held.ypr) mean += v(axis);
      mean /= static_cast<double>(n);
      for (size_t lag = 0; lag <= p; ++lag) {
        double s = 0.0;
        for (size_t t = lag; t < n; ++t) {
          s += (held.ypr[t](axis) - mean) * (held.ypr[t - lag](axis) - mean);
        }
        autocov[static_cast<size_t>(axis)][lag] += s;
      }
    }
    frames += static_cast<double>(n);
  }
  if (!(frames > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "noise model: no database motion of at least " +
                                                      std::to_string(4 * p) + " frames");
  }
  for (size_t axis = 0; axis < 3; ++axis) {
    std::vector<double>& r = autocov[axis];
    for (double& v : r) v /= frames;
    model.std_rad[axis] = std::sqrt(std::max(0.0, r[0]));
    if (!(r[0] > 1e-18)) {
      model.coefficients[axis].assign(p, 0.0);
      continue;
    }
    Eigen::MatrixXd toeplitz(order, order);
    Eigen::VectorXd rhs(order);
    for (size_t i = 0; i < p; ++i) {
      rhs(static_cast<Eigen::Index>(i)) = r[i + 1];
      for (size_t j = 0; j < p; ++j) {
        toeplitz(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            r[i > j ? i - j : j - i];
      }
    }
    // A tiny diagonal load keeps the system positive definite for near-deterministic motion.
    toeplitz.diagonal().array() += 1e-9 * r[0];
    const Eigen::VectorXd a = toeplitz.ldlt().solve(rhs);
    model.coefficients[axis].assign(a.data(), a.data() + a.size());
  }
  return model;
}

AngleSeries NoiseMotion(const NoiseModel& model, int64_t frames, double start_time_s,
                        uint64_t seed) {
  AngleSeries out;
  out.fps = model.fps;
  out.start_time_s = start_time_s;
  const auto n = static_cast<size_t>(std::max<int64_t>(0, frames));
  out.ypr.assign(n, Eigen::Vector3d::Zero());
  out.valid.assign(n, 1);
  SplitMix64 rng = Rng(seed);
  for (size_t axis = 0; axis < 3; ++axis) {
    const std::vector<double>& a = model.coefficients[axis];
    const size_t burn = 20 * a.size() + 300;
    std::vector<double> x(n + burn, 0.0);
    for (size_t t = 0; t < x.size(); ++t) {
      double v = rng.Gaussian();
      for (size_t k = 0; k < a.size() && k < t; ++k) v += a[k] * x[t - 1 - k];
      x[t] = v;
    }
    std::vector<double> kept(x.begin() + static_cast<std::ptrdiff_t>(burn), x.end());
    const double mean = Mean(kept);
    const double sd = StdDev(kept);
    const double scale = sd > 0.0 ? model.std_rad[axis] / sd : 0.0;
    for (size_t t = 0; t < n; ++t) {
      out.ypr[t](static_cast<Eigen::Index>(axis)) = (kept[t] - mean) * scale;
    }
  }
  return out;
}

Result<AngleSeries> MismatchedMotion(const std::vector<const AngleSeries*>& others, int64_t frames,
                                     double start_time_s, uint64_t seed) {
  std::vector<AngleSeries> usable;
  for (const AngleSeries* s : others) {
    AngleSeries held = HoldGaps(*s);
    if (held.size() > 0 && held.valid[0] != 0) usable.push_back(std::move(held));
  }
  if (usable.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "mismatched motion: no other take with motion");
  }
  SplitMix64 rng = Rng(seed);
  const AngleSeries& source = usable[rng.Below(usable.size())];
  const auto m = static_cast<uint64_t>(source.size());
  const uint64_t offset = rng.Below(m);
  AngleSeries out;
  out.fps = source.fps;
  out.start_time_s = start_time_s;
  const auto n = static_cast<size_t>(std::max<int64_t>(0, frames));
  out.ypr.resize(n);
  out.valid.assign(n, 1);
  for (size_t t = 0; t < n; ++t) out.ypr[t] = source.ypr[(offset + t) % m];
  return out;
}

AngleSeries ProceduralMotion(const std::vector<double>& intensity_db, double fps,
                             double start_time_s, const std::array<double, 3>& axis_std_rad,
                             const ProceduralParams& params, uint64_t seed) {
  AngleSeries out;
  out.fps = fps;
  out.start_time_s = start_time_s;
  const size_t n = intensity_db.size();
  out.ypr.assign(n, Eigen::Vector3d::Zero());
  out.valid.assign(n, 1);
  if (n == 0) return out;
  const double top = *std::max_element(intensity_db.begin(), intensity_db.end());
  std::vector<double> loudness(n);
  for (size_t i = 0; i < n; ++i) {
    loudness[i] = std::max(0.0, intensity_db[i] - (top - params.loudness_range_db));
  }
  PeakParams peak_params;
  peak_params.min_spacing_s = params.peak_spacing_s;
  peak_params.min_relative_height = params.peak_relative_height;
  const std::vector<double> peaks = SpeedPeaks(loudness, fps, peak_params);
  // Nods: pitch down and back, a raised-cosine bump centred on each peak.
  const double nod = params.nod_amplitude * axis_std_rad[1];
  const double half = 0.5 * params.nod_duration_s;
  for (double peak : peaks) {
    const auto a = static_cast<int64_t>(std::floor((peak - half) * fps));
    const auto b = static_cast<int64_t>(std::ceil((peak + half) * fps));
    for (int64_t k = std::max<int64_t>(0, a); k <= b && k < static_cast<int64_t>(n); ++k) {
      const double u = (static_cast<double>(k) / fps - peak) / half;  // -1 .. 1
      if (std::abs(u) >= 1.0) continue;
      out.ypr[static_cast<size_t>(k)](1) += nod * 0.5 * (1.0 + std::cos(M_PI * u));
    }
  }
  // Sway: first-order low-passed Gaussian noise, scaled per axis.
  SplitMix64 rng = Rng(seed);
  const double alpha = std::exp(-1.0 / (params.sway_time_s * fps));
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> x(n);
    double state = rng.Gaussian();
    for (size_t i = 0; i < n; ++i) {
      state = alpha * state + std::sqrt(1.0 - alpha * alpha) * rng.Gaussian();
      x[i] = state;
    }
    const double mean = Mean(x);
    const double sd = StdDev(x);
    const double scale =
        sd > 0.0 ? params.sway_amplitude * axis_std_rad[static_cast<size_t>(axis)] / sd : 0.0;
    for (size_t i = 0; i < n; ++i) out.ypr[i](axis) += (x[i] - mean) * scale;
  }
  return out;
}

}  // namespace headmotion::evaluation
