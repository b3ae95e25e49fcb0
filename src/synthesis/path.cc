#include "headmotion/synthesis/path.h"

#include <limits>

#include "headmotion/core/result.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

SegmentEnds EndsOf(const database::Database& db, int64_t segment) {
  const auto s = static_cast<size_t>(segment);
  const database::SegmentRecord rec = db.segment(s);
  const database::TakeInfo& take = db.take(static_cast<size_t>(rec.take));
  const Eigen::Quaterniond neutral = take.neutral.rotation.cast<double>();
  const database::Boundary a = db.start_boundary(s);
  const database::Boundary b = db.end_boundary(s);
  SegmentEnds e;
  e.segment = segment;
  e.start_phi = RelativeTo(a.pose.rotation.cast<double>(), neutral);
  e.end_phi = RelativeTo(b.pose.rotation.cast<double>(), neutral);
  e.start_w = a.angular_velocity.cast<double>();
  e.end_w = b.angular_velocity.cast<double>();
  if (segment + 1 < take.first_segment + take.segment_count && db.segment(s + 1).begin == rec.end) {
    e.next = segment + 1;
  }
  int64_t source_take = rec.take;
  if (take.mirrored) {
    const int64_t t = db.FindTake(take.source_id);
    if (t >= 0) source_take = t;
  }
  e.source =
      db.take(static_cast<size_t>(source_take)).first_segment + (segment - take.first_segment);
  return e;
}

TransitionTerms Transition(const SegmentEnds& from, const SegmentEnds& to,
                           const PathParams& params) {
  TransitionTerms t;
  t.position =
      params.position_weight * (to.start_phi - from.end_phi).norm() / params.position_scale_rad;
  t.velocity =
      params.velocity_weight * (to.start_w - from.end_w).norm() / params.velocity_scale_rad_s;
  if (from.next == to.segment) t.consecutive = -params.consecutive_bonus;
  if (from.source == to.source) t.repeat = params.repeat_penalty;
  return t;
}

Lattice BuildLattice(const database::Database& db,
                     const std::vector<std::vector<Candidate>>& candidates,
                     const PathParams& params, const std::vector<std::vector<double>>& extra) {
  Lattice lattice;
  const size_t k_count = candidates.size();
  lattice.node.resize(k_count);
  std::vector<std::vector<SegmentEnds>> ends(k_count);
  for (size_t k = 0; k < k_count; ++k) {
    for (size_t i = 0; i < candidates[k].size(); ++i) {
      double cost = params.alpha * candidates[k][i].cost;
      if (k < extra.size() && i < extra[k].size()) cost += extra[k][i];
      lattice.node[k].push_back(cost);
      ends[k].push_back(EndsOf(db, candidates[k][i].segment));
    }
  }
  if (k_count > 1) lattice.transition.resize(k_count - 1);
  for (size_t k = 0; k + 1 < k_count; ++k) {
    const size_t n = ends[k].size(), m = ends[k + 1].size();
    lattice.transition[k].resize(n * m);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < m; ++j) {
        lattice.transition[k][i * m + j] =
            params.beta * Transition(ends[k][i], ends[k + 1][j], params).total();
      }
    }
  }
  return lattice;
}

ForwardPass RunForward(const Lattice& lattice) {
  ForwardPass f;
  const size_t k_count = lattice.stages();
  f.cost.resize(k_count);
  f.back.resize(k_count);
  for (size_t k = 0; k < k_count; ++k) {
    const size_t m = lattice.node[k].size();
    HM_ASSERT(m > 0);
    f.cost[k].assign(m, std::numeric_limits<double>::infinity());
    f.back[k].assign(m, -1);
    if (k == 0) {
      f.cost[0] = lattice.node[0];
      continue;
    }
    const size_t n = lattice.node[k - 1].size();
    for (size_t j = 0; j < m; ++j) {
      double best = std::numeric_limits<double>::infinity();
      int arg = -1;
      for (size_t i = 0; i < n; ++i) {
        const double c = f.cost[k - 1][i] + lattice.transition[k - 1][i * m + j];
        if (c < best) {  // Strict: ties keep the lower index.
          best = c;
          arg = static_cast<int>(i);
        }
      }
      f.cost[k][j] = best + lattice.node[k][j];
      f.back[k][j] = arg;
    }
  }
  return f;
}

std::vector<int> Backtrack(const ForwardPass& forward) {
  const size_t k_count = forward.cost.size();
  std::vector<int> path(k_count, 0);
  if (k_count == 0) return path;
  const std::vector<double>& last = forward.cost.back();
  int best = 0;
  for (size_t j = 1; j < last.size(); ++j) {
    if (last[j] < last[static_cast<size_t>(best)]) best = static_cast<int>(j);
  }
  path[k_count - 1] = best;
  for (size_t k = k_count - 1; k > 0; --k) {
    path[k - 1] = forward.back[k][static_cast<size_t>(path[k])];
  }
  return path;
}

}  // namespace headmotion::synthesis
