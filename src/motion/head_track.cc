#include "headmotion/motion/head_track.h"

#include <algorithm>
#include <cmath>

namespace headmotion::motion {

Eigen::Quaterniond FromYawPitchRoll(const YawPitchRoll& a) {
  Eigen::Quaterniond q = Eigen::AngleAxisd(a.yaw, Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitX()) *
                         Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitZ());
  return q.normalized();
}

YawPitchRoll ToYawPitchRoll(const Eigen::Quaterniond& rotation) {
  // R = Ry(y) Rx(p) Rz(r):
  //   R(1,2) = -sin p, R(0,2) = sin y cos p, R(2,2) = cos y cos p,
  //   R(1,0) = cos p sin r, R(1,1) = cos p cos r.
  Eigen::Matrix3d m = rotation.normalized().toRotationMatrix();
  YawPitchRoll a;
  double sp = std::clamp(-m(1, 2), -1.0, 1.0);
  a.pitch = std::asin(sp);
  if (std::abs(sp) < 1.0 - 1e-12) {
    a.yaw = std::atan2(m(0, 2), m(2, 2));
    a.roll = std::atan2(m(1, 0), m(1, 1));
  } else {
    // Gimbal lock: only yaw - roll (or yaw + roll) is defined; put it all in yaw.
    a.roll = 0.0;
    a.yaw = std::atan2(-m(2, 0), m(0, 0));
  }
  return a;
}

std::vector<Gap> HeadTrack::Gaps() const {
  std::vector<Gap> gaps;
  if (valid.empty()) return gaps;
  int64_t n = size();
  for (int64_t i = 0; i < n;) {
    if (valid[i]) {
      ++i;
      continue;
    }
    int64_t j = i;
    while (j < n && !valid[j]) ++j;
    gaps.push_back({i, j - i});
    i = j;
  }
  return gaps;
}

Status Validate(const HeadTrack& t) {
  auto fail = [&](const std::string& what) {
    return MakeError(ErrorCode::kData, t.info.source_file, "", what);
  };
  if (!(t.fps > 0.0) || !std::isfinite(t.fps)) return fail("frame rate must be positive");
  if (t.rotations.empty()) return fail("head track has no frames");
  size_t n = t.rotations.size();
  if (!t.translations_m.empty() && t.translations_m.size() != n) {
    return fail("translation count differs from rotation count");
  }
  if (!t.valid.empty() && t.valid.size() != n) return fail("validity mask has the wrong size");
  if (!t.residual_mm.empty() && t.residual_mm.size() != n) {
    return fail("residual count differs from rotation count");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!t.is_valid(static_cast<int64_t>(i))) continue;
    const auto& q = t.rotations[i];
    if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
      return fail("frame " + std::to_string(i) + ": rotation is not a unit quaternion");
    }
    if (!t.translations_m.empty() && !t.translations_m[i].allFinite()) {
      return fail("frame " + std::to_string(i) + ": translation is not finite");
    }
  }
  return Status::Ok();
}

HeadTrack Mirror(const HeadTrack& track) {
  HeadTrack m = track;
  for (auto& q : m.rotations) q = Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
  for (auto& t : m.translations_m) t.x() = -t.x();
  m.info.notes.push_back("mirrored across the sagittal plane");
  return m;
}

GapReport FillGaps(HeadTrack& track, double max_gap_s) {
  GapReport report;
  int64_t n = track.size();
  for (const Gap& gap : track.Gaps()) {
    int64_t before = gap.first_frame - 1;
    int64_t after = gap.first_frame + gap.frame_count;
    bool inner = before >= 0 && after < n;
    if (!inner || static_cast<double>(gap.frame_count) / track.fps > max_gap_s) {
      report.remaining.push_back(gap);
      continue;
    }
    const Eigen::Quaterniond q0 = track.rotations[before], q1 = track.rotations[after];
    for (int64_t i = gap.first_frame; i < after; ++i) {
      double u = static_cast<double>(i - before) / static_cast<double>(after - before);
      track.rotations[i] = q0.slerp(u, q1).normalized();
      if (track.has_translation()) {
        track.translations_m[i] =
            (1.0 - u) * track.translations_m[before] + u * track.translations_m[after];
      }
      track.valid[i] = 1;
    }
    report.filled.push_back(gap);
  }
  return report;
}

Result<HeadTrack> Resample(const HeadTrack& track, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    return MakeError(ErrorCode::kInvalidArgument, "resampling rate must be positive");
  }
  HeadTrack out;
  out.fps = fps;
  out.start_time_s = track.start_time_s;
  out.info = track.info;
  int64_t n = track.size();
  if (n == 0) return out;
  // Same span: frames cover [0, n / fps_in).
  auto m = static_cast<int64_t>(std::floor(track.duration_s() * fps + 1e-9));
  m = std::max<int64_t>(m, 1);
  out.rotations.resize(m);
  if (track.has_translation()) out.translations_m.resize(m);
  if (!track.valid.empty()) out.valid.resize(m);
  if (!track.residual_mm.empty()) out.residual_mm.resize(m);
  for (int64_t k = 0; k < m; ++k) {
    double src = static_cast<double>(k) / fps * track.fps;
    auto i0 = std::min<int64_t>(static_cast<int64_t>(std::floor(src)), n - 1);
    int64_t i1 = std::min<int64_t>(i0 + 1, n - 1);
    double u = std::clamp(src - static_cast<double>(i0), 0.0, 1.0);
    Eigen::Quaterniond q0 = track.rotations[i0], q1 = track.rotations[i1];
    out.rotations[k] = q0.slerp(u, q1).normalized();
    if (track.has_translation()) {
      out.translations_m[k] = (1.0 - u) * track.translations_m[i0] + u * track.translations_m[i1];
    }
    if (!track.valid.empty()) {
      // A new frame is valid only if both neighbours it blends are valid.
      out.valid[k] = (track.valid[i0] && (u == 0.0 || track.valid[i1])) ? 1 : 0;
    }
    if (!track.residual_mm.empty()) {
      out.residual_mm[k] =
          static_cast<float>((1.0 - u) * track.residual_mm[i0] + u * track.residual_mm[i1]);
    }
  }
  return out;
}

Result<HeadTrack> SampleTimeline(const HeadTrack& track, double start_time_s, double fps,
                                 int64_t count) {
  if (!(fps > 0.0) || !std::isfinite(fps) || !std::isfinite(start_time_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "sampling rate must be positive");
  }
  if (count < 0) return MakeError(ErrorCode::kInvalidArgument, "negative frame count");
  HeadTrack out;
  out.fps = fps;
  out.start_time_s = start_time_s;
  out.info = track.info;
  const auto m = static_cast<size_t>(count);
  out.rotations.assign(m, Eigen::Quaterniond::Identity());
  if (track.has_translation()) out.translations_m.assign(m, Eigen::Vector3d::Zero());
  out.valid.assign(m, 0);
  if (!track.residual_mm.empty()) out.residual_mm.assign(m, 0.0F);
  const int64_t n = track.size();
  if (n == 0) return out;
  // Frame positions within 1e-6 of a source frame snap onto it, so that sampling a track
  // at its own rate and phase reproduces it exactly.
  constexpr double kSnap = 1e-6;
  for (size_t k = 0; k < m; ++k) {
    const double t = start_time_s + static_cast<double>(k) / fps;
    double src = (t - track.start_time_s) * track.fps;
    if (src < -kSnap || src > static_cast<double>(n - 1) + kSnap) continue;
    src = std::clamp(src, 0.0, static_cast<double>(n - 1));
    auto i0 = static_cast<int64_t>(std::floor(src + kSnap));
    i0 = std::min<int64_t>(i0, n - 1);
    double u = src - static_cast<double>(i0);
    if (u < kSnap) u = 0.0;
    const int64_t i1 = u == 0.0 ? i0 : i0 + 1;
    if (!track.is_valid(i0) || !track.is_valid(i1)) continue;
    out.rotations[k] = u == 0.0 ? track.rotations[i0]
                                : track.rotations[i0].slerp(u, track.rotations[i1]).normalized();
    if (track.has_translation()) {
      out.translations_m[k] = (1.0 - u) * track.translations_m[i0] + u * track.translations_m[i1];
    }
    if (!track.residual_mm.empty()) {
      out.residual_mm[k] =
          static_cast<float>((1.0 - u) * track.residual_mm[i0] + u * track.residual_mm[i1]);
    }
    out.valid[k] = 1;
  }
  return out;
}

}  // namespace headmotion::motion
