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

namespace {

// RMS distance of rotation vectors from their mean; 0 when there are none.
double RmsAroundMean(const std::vector<Eigen::Vector3d>& phi) {
  if (phi.empty()) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : phi) mean += v;
  mean /= static_cast<double>(phi.size());
  double sum = 0.0;
  for (const Eigen::Vector3d& v : phi) sum += (v - mean).squaredNorm();
  return std::sqrt(sum / static_cast<double>(phi.size()));
}

}  // namespace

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

std::vector<double> SegmentExcursions(const database::Database& db) {
  std::vector<double> out(db.segment_count(), 0.0);
  std::vector<Eigen::Vector3d> phi;
  for (size_t s = 0; s < db.segment_count(); ++s) {
    const database::SegmentRecord seg = db.segment(s);
    if (!seg.usable()) continue;
    const auto t = static_cast<size_t>(seg.take);
    const Eigen::Quaterniond neutral = db.take(t).neutral.rotation.cast<double>();
    phi.clear();
    for (int64_t f = seg.begin; f < seg.end; ++f) {
      phi.push_back(RelativeTo(db.pose(t, f).rotation.cast<double>(), neutral));
    }
    out[s] = RmsAroundMean(phi);
  }
  return out;
}

namespace {

// -weight * ln(activity) * z per segment, z the standardised log quickness over the usable
// ones: the mean angular speed over the RMS excursion (at least 1 degree), how often the head
// turns for how far it goes. By its speed alone a busy segment is mostly a wide one, and
// width is the intensity's; by its amplitude from the neutral pose a calm one would be one
// held far from it.
std::vector<double> ActivityCosts(const database::Database& db, const DirectionParams& params) {
  const std::vector<double> speeds = SegmentSpeeds(db);
  const std::vector<double> excursions = SegmentExcursions(db);
  // A still segment would give log 0: speeds below a hundredth of a degree per second count as
  // that much.
  constexpr double kFloorRadS = 1.7e-4;
  constexpr double kExcursionFloorRad = M_PI / 180.0;
  std::vector<double> logs(speeds.size(), 0.0);
  double sum = 0.0, sum2 = 0.0;
  size_t n = 0;
  for (size_t s = 0; s < speeds.size(); ++s) {
    if (!db.segment(s).usable()) continue;
    logs[s] = std::log(std::max(speeds[s], kFloorRadS)) -
              std::log(std::max(excursions[s], kExcursionFloorRad));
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
  }
  if (!params.styles.empty()) HM_RETURN_IF_ERROR(MarkStyledTakes(db, params, direction));
  return direction;
}

double AmplitudeGain(const std::vector<Eigen::Vector3d>& reference,
                     const std::vector<Eigen::Vector3d>& motion) {
  // Below a nanoradian a motion counts as still.
  constexpr double kStillRad = 1e-9;
  const double r = RmsAroundMean(reference), a = RmsAroundMean(motion);
  if (!(a > kStillRad) || !(r > kStillRad)) return 1.0;
  return std::clamp(r / a, 0.25, 4.0);
}

MatchParams DirectedMatch(const MatchParams& match, const DirectionParams& direction) {
  MatchParams out = match;
  if (!direction.styles.empty()) out.c = direction.style_contour_weight;
  return out;
}

PathParams DirectedPath(const PathParams& path, const DirectionParams& direction) {
  PathParams out = path;
  if (direction.activity != 1.0) {
    out.consecutive_bonus = path.consecutive_bonus / (direction.activity * direction.activity);
  }
  return out;
}

JoinParams DirectedJoin(const JoinParams& join, const DirectionParams& direction) {
  JoinParams out = join;
  if (direction.activity != 1.0) out.drift_time_s = join.drift_time_s / direction.activity;
  return out;
}

prosody::SegmentationParams DirectedSegmentation(const prosody::SegmentationParams& segmentation,
                                                 const DirectionParams& direction) {
  prosody::SegmentationParams out = segmentation;
  if (direction.activity != 1.0) {
    out.max_gap_s = std::min(segmentation.max_gap_s / direction.activity,
                             kLongestDirectedGap * segmentation.min_pause_s);
  }
  return out;
}

}  // namespace headmotion::synthesis
