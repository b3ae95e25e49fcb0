#include "headmotion/synthesis/direction.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "synthesis/rotation.h"

namespace headmotion::synthesis {

std::vector<int64_t> Direction::StyledTakes() const {
  std::vector<int64_t> out;
  for (size_t t = 0; t < styled.size(); ++t) {
    if (styled[t] != 0) out.push_back(static_cast<int64_t>(t));
  }
  return out;
}

std::vector<double> SegmentSpeeds(const database::Database& db) {
  std::vector<double> speeds(db.segment_count(), 0.0);
  const double step = db.build().params.pitch.time_step_s;
  for (size_t s = 0; s < db.segment_count(); ++s) {
    const database::SegmentRecord seg = db.segment(s);
    if (!seg.usable() || seg.length() < 2) continue;
    const auto t = static_cast<size_t>(seg.take);
    double angle = 0.0;
    Eigen::Quaternionf previous = db.pose(t, seg.begin).rotation;
    for (int64_t f = seg.begin + 1; f < seg.end; ++f) {
      const Eigen::Quaternionf q = db.pose(t, f).rotation;
      angle += static_cast<double>(q.angularDistance(previous));
      previous = q;
    }
    speeds[s] = angle / (static_cast<double>(seg.length() - 1) * step);
  }
  return speeds;
}

namespace {

// RMS rotation from the take's neutral pose of every usable segment (rad); 0 for the others.
std::vector<double> SegmentAmplitudes(const database::Database& db) {
  std::vector<double> out(db.segment_count(), 0.0);
  for (size_t s = 0; s < db.segment_count(); ++s) {
    const database::SegmentRecord seg = db.segment(s);
    if (!seg.usable()) continue;
    const auto t = static_cast<size_t>(seg.take);
    const Eigen::Quaterniond neutral = db.take(t).neutral.rotation.cast<double>();
    double sum = 0.0;
    for (int64_t f = seg.begin; f < seg.end; ++f) {
      sum += RelativeTo(db.pose(t, f).rotation.cast<double>(), neutral).squaredNorm();
    }
    out[s] = std::sqrt(sum / static_cast<double>(seg.length()));
  }
  return out;
}

// -weight * ln(activity) * z per segment, z the standardised log speed over the usable ones.
std::vector<double> ActivityCosts(const database::Database& db, const DirectionParams& params) {
  const std::vector<double> speeds = SegmentSpeeds(db);
  // A still segment would give log 0: speeds below a hundredth of a degree per second count as
  // that much.
  constexpr double kFloorRadS = 1.7e-4;
  std::vector<double> logs(speeds.size(), 0.0);
  double sum = 0.0, sum2 = 0.0;
  size_t n = 0;
  for (size_t s = 0; s < speeds.size(); ++s) {
    if (!db.segment(s).usable()) continue;
    logs[s] = std::log(std::max(speeds[s], kFloorRadS));
    sum += logs[s];
    sum2 += logs[s] * logs[s];
    ++n;
  }
  std::vector<double> costs(speeds.size(), 0.0);
  if (n < 2) return costs;
  const double mean = sum / static_cast<double>(n);
  const double sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
  if (!(sd > 1e-9)) return costs;
  const double scale = -params.activity_weight * std::log(params.activity);
  for (size_t s = 0; s < speeds.size(); ++s) {
    if (db.segment(s).usable()) costs[s] = scale * (logs[s] - mean) / sd;
  }
  return costs;
}

// Marks the takes with any of params.styles; fails on a style no take has.
Status MarkStyledTakes(const database::Database& db, const DirectionParams& params,
                       Direction& direction) {
  direction.styled.assign(db.take_count(), 0);
  for (const std::string& tag : params.styles) {
    bool found = false;
    for (size_t t = 0; t < db.take_count(); ++t) {
      if (!database::HasStyle(db.take(t), tag)) continue;
      direction.styled[t] = 1;
      found = true;
    }
    if (!found) {
      std::string list;
      for (const std::string& s : database::DatabaseStyles(db)) {
        list += (list.empty() ? "" : ", ") + s;
      }
      return MakeError(ErrorCode::kInvalidArgument, db.path(), "--style",
                       "no take has the style '" + tag + "'; the database's styles: " + list);
    }
  }
  bool usable = false;
  for (size_t s = 0; s < db.segment_count() && !usable; ++s) {
    const database::SegmentRecord seg = db.segment(s);
    usable = seg.usable() && direction.styled[static_cast<size_t>(seg.take)] != 0;
  }
  if (!usable) {
    return MakeError(ErrorCode::kData, db.path(), "--style",
                     "the takes with the requested styles have no segment with complete motion");
  }
  return Status::Ok();
}

}  // namespace

Result<Direction> PrepareDirection(const database::Database& db, const DirectionParams& params) {
  Direction direction;
  direction.style_weight = params.style_weight;
  direction.activity = params.activity;
  if (params.activity != 1.0) {
    direction.activity_cost = ActivityCosts(db, params);
    direction.segment_amplitude = SegmentAmplitudes(db);
  }
  if (!params.styles.empty()) HM_RETURN_IF_ERROR(MarkStyledTakes(db, params, direction));
  return direction;
}

double AmplitudeGain(const Direction& direction,
                     const std::vector<std::pair<int64_t, int64_t>>& chosen,
                     const std::vector<std::pair<int64_t, int64_t>>& reference) {
  if (direction.segment_amplitude.empty()) return 1.0;
  auto mean = [&](const std::vector<std::pair<int64_t, int64_t>>& segments) {
    double sum = 0.0, frames = 0.0;
    for (const auto& [segment, length] : segments) {
      sum +=
          direction.segment_amplitude[static_cast<size_t>(segment)] * static_cast<double>(length);
      frames += static_cast<double>(length);
    }
    return frames > 0.0 ? sum / frames : 0.0;
  };
  const double a = mean(chosen), r = mean(reference);
  if (!(a > 0.0) || !(r > 0.0)) return 1.0;
  return std::clamp(r / a, 0.25, 4.0);
}

PathParams DirectedPath(const PathParams& path, const DirectionParams& direction) {
  PathParams out = path;
  if (direction.activity != 1.0) {
    out.consecutive_bonus = path.consecutive_bonus / direction.activity;
  }
  return out;
}

}  // namespace headmotion::synthesis
