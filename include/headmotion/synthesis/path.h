// headmotion synthesis, path search: the Viterbi search of Chuang & Bregler's section 3.2.2
// over the K x N lattice of stage-2 candidates, minimising sum_k (alpha S_k + beta G_k,k+1).
// Building the lattice (node and transition costs), the forward pass and the backtrack are
// separate, so each can be tested alone; ties always go to the lower candidate index.
//
//   Lattice lattice = BuildLattice(db, candidates, params.path, {});
//   ForwardPass forward = RunForward(lattice);
//   std::vector<int> path = Backtrack(forward);   // one candidate index per input segment
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "headmotion/database/database.h"
#include "headmotion/synthesis/matching.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

// The terms of one transition cost G (before beta).
struct TransitionTerms {
  double position = 0.0;     // |dphi| / position_scale, weighted.
  double velocity = 0.0;     // |dw| / velocity_scale, weighted.
  double consecutive = 0.0;  // -consecutive_bonus when the next segment follows in the database.
  double repeat = 0.0;       // repeat_penalty for the same recorded segment (or its mirror).
  double total() const { return position + velocity + consecutive + repeat; }
};

// Boundary data of a database segment in the form the transition cost compares.
struct SegmentEnds {
  Eigen::Vector3d start_phi = Eigen::Vector3d::Zero();  // Rotation vector re the take's neutral.
  Eigen::Vector3d end_phi = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_w = Eigen::Vector3d::Zero();  // Angular velocity (rad/s).
  Eigen::Vector3d end_w = Eigen::Vector3d::Zero();
  int64_t segment = 0;
  int64_t next = -1;   // The segment that follows it in its take's recording, or -1.
  int64_t source = 0;  // Same for a segment and its mirror image (the recorded segment).
};
SegmentEnds EndsOf(const database::Database& db, int64_t segment);

TransitionTerms Transition(const SegmentEnds& from, const SegmentEnds& to,
                           const PathParams& params);

// Costs per node (alpha * S plus any penalty and noise) and per transition (beta * G).
struct Lattice {
  std::vector<std::vector<double>> node;  // [k][i]
  // transition[k][i * N_{k+1} + j]: from candidate i of stage k to j of stage k + 1.
  std::vector<std::vector<double>> transition;
  size_t stages() const { return node.size(); }
};

// Extra per-node costs, e.g. repeat penalties from earlier phrases or variant noise:
// extra[k][i] (empty = none).
Lattice BuildLattice(const database::Database& db,
                     const std::vector<std::vector<Candidate>>& candidates,
                     const PathParams& params, const std::vector<std::vector<double>>& extra);

struct ForwardPass {
  std::vector<std::vector<double>> cost;  // Best cost of a path ending at [k][i].
  std::vector<std::vector<int>> back;     // Its predecessor at k - 1 (-1 at k = 0).
};

// Requires every stage to have at least one node (HM_ASSERT).
ForwardPass RunForward(const Lattice& lattice);
// The best path: one node index per stage (empty for an empty lattice).
std::vector<int> Backtrack(const ForwardPass& forward);

}  // namespace headmotion::synthesis
