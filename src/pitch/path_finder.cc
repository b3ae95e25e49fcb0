#include "headmotion/pitch/path_finder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/large_buffer.h"

namespace headmotion::pitch {

float LocalScore(const Candidate& c, const PitchParams& params) {
  return c.frequency_hz > 0.0f
             ? static_cast<float>(c.strength - params.octave_cost *
                                                   std::log2(params.ceiling_hz / c.frequency_hz))
             : c.strength;
}

PathLattice BuildLattice(const std::vector<FrameAnalysis>& frames, const PitchParams& params) {
  PathLattice lattice;
  lattice.frames = static_cast<int64_t>(frames.size());
  lattice.width = params.max_candidates;
  const size_t size = frames.size() * static_cast<size_t>(lattice.width);
  headmotion::internal::AssignLarge(lattice.frequency_hz, size, -1.0f);
  headmotion::internal::AssignLarge(lattice.local_score, size,
                                    -std::numeric_limits<float>::infinity());
  // Praat's costs are per 10 ms; scaling keeps a path's preference independent of frame rate.
  const double correction = 0.01 / params.time_step_s;
  lattice.octave_jump_cost = static_cast<float>(params.octave_jump_cost * correction);
  lattice.voiced_unvoiced_cost = static_cast<float>(params.voiced_unvoiced_cost * correction);
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto& candidates = frames[k].candidates;
    for (size_t j = 0; j < candidates.size() && j < static_cast<size_t>(lattice.width); ++j) {
      const Candidate& c = candidates[j];
      size_t node = k * lattice.width + j;
      lattice.frequency_hz[node] = c.frequency_hz;
      lattice.local_score[node] = LocalScore(c, params);
    }
  }
  return lattice;
}

namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

float Transition(float octave_jump_cost, float voiced_unvoiced_cost, float f1, float f2) {
  bool voiced1 = f1 > 0.0f, voiced2 = f2 > 0.0f;
  if (!voiced1 && !voiced2) return 0.0f;
  if (voiced1 != voiced2) return voiced_unvoiced_cost;
  return octave_jump_cost * std::abs(std::log2(f1 / f2));
}

// One frame of the forward pass: the best score into each node of a frame (frequencies f2,
// local scores `local`) from the scores `prev` of the frame before (frequencies f1), and the
// best predecessor of each used node in `back`.
void ForwardStep(const float* f1, const double* prev, const float* f2, const float* local, size_t w,
                 float octave_jump_cost, float voiced_unvoiced_cost, double* cur, int8_t* back) {
  for (size_t j2 = 0; j2 < w; ++j2) {
    cur[j2] = kNone;
    if (f2[j2] < 0.0f) continue;
    double best = kNone;
    int best_j1 = -1;
    for (size_t j1 = 0; j1 < w; ++j1) {
      if (f1[j1] < 0.0f) continue;
      double value = prev[j1] - Transition(octave_jump_cost, voiced_unvoiced_cost, f1[j1], f2[j2]);
      if (value > best) {  // Strict: ties keep the lowest index.
        best = value;
        best_j1 = static_cast<int>(j1);
      }
    }
    cur[j2] = best + local[j2];
    back[j2] = static_cast<int8_t>(best_j1);
  }
}

}  // namespace

float TransitionCost(const PathLattice& lattice, float f1, float f2) {
  return Transition(lattice.octave_jump_cost, lattice.voiced_unvoiced_cost, f1, f2);
}

ForwardPass RunForward(const PathLattice& lattice) {
  ForwardPass pass;
  pass.frames = lattice.frames;
  pass.width = lattice.width;
  const size_t w = lattice.width;
  HM_ASSERT(lattice.width <= std::numeric_limits<int8_t>::max());
  headmotion::internal::AssignLarge(pass.back, lattice.local_score.size(), int8_t{-1});
  if (lattice.frames == 0) return pass;
  std::vector<double> prev(w, kNone), cur(w, kNone);
  for (size_t j = 0; j < w; ++j) {
    if (lattice.frequency_hz[j] >= 0.0f) prev[j] = lattice.local_score[j];
  }
  for (int64_t k = 1; k < lattice.frames; ++k) {
    const size_t before = (k - 1) * w, at = k * w;
    ForwardStep(lattice.frequency_hz.data() + before, prev.data(), lattice.frequency_hz.data() + at,
                lattice.local_score.data() + at, w, lattice.octave_jump_cost,
                lattice.voiced_unvoiced_cost, cur.data(), pass.back.data() + at);
    prev.swap(cur);
  }
  pass.last_score = std::move(prev);
  return pass;
}

ForwardSearch::ForwardSearch(const PitchParams& params, int64_t frames) : params_(params) {
  HM_ASSERT(params.max_candidates <= std::numeric_limits<int8_t>::max() && frames >= 0);
  // As BuildLattice.
  const double correction = 0.01 / params.time_step_s;
  octave_jump_cost_ = static_cast<float>(params.octave_jump_cost * correction);
  voiced_unvoiced_cost_ = static_cast<float>(params.voiced_unvoiced_cost * correction);
  pass_.frames = frames;
  pass_.width = params.max_candidates;
  const auto w = static_cast<size_t>(pass_.width);
  headmotion::internal::AssignLarge(pass_.back, static_cast<size_t>(frames) * w, int8_t{-1});
  frequency_.assign(2 * w, -1.0f);
  score_.assign(w, -std::numeric_limits<float>::infinity());
  prev_.assign(w, kNone);
  cur_.assign(w, kNone);
}

void ForwardSearch::Add(const FrameAnalysis& frame) {
  HM_ASSERT(added_ < pass_.frames);
  const auto w = static_cast<size_t>(pass_.width);
  // This frame's row of the lattice (BuildLattice) after the one before.
  float* before = frequency_.data() + (added_ % 2) * w;
  float* at = frequency_.data() + ((added_ + 1) % 2) * w;
  std::fill(at, at + w, -1.0f);
  std::fill(score_.begin(), score_.end(), -std::numeric_limits<float>::infinity());
  const auto& candidates = frame.candidates;
  for (size_t j = 0; j < candidates.size() && j < w; ++j) {
    at[j] = candidates[j].frequency_hz;
    score_[j] = LocalScore(candidates[j], params_);
  }
  if (added_ == 0) {
    for (size_t j = 0; j < w; ++j) prev_[j] = at[j] >= 0.0f ? score_[j] : kNone;
  } else {
    ForwardStep(before, prev_.data(), at, score_.data(), w, octave_jump_cost_,
                voiced_unvoiced_cost_, cur_.data(), pass_.back.data() + added_ * w);
    prev_.swap(cur_);
  }
  ++added_;
}

ForwardPass ForwardSearch::Finish() {
  HM_ASSERT(added_ == pass_.frames);
  if (pass_.frames > 0) pass_.last_score = std::move(prev_);
  ForwardPass pass = std::move(pass_);
  pass_ = ForwardPass{};
  return pass;
}

std::vector<int> Backtrack(const ForwardPass& pass) {
  std::vector<int> path(static_cast<size_t>(pass.frames), 0);
  if (pass.frames == 0) return path;
  const size_t w = pass.width;
  int best = 0;
  for (size_t j = 1; j < w; ++j) {
    if (pass.last_score[j] > pass.last_score[best]) best = static_cast<int>(j);
  }
  for (int64_t k = pass.frames - 1; k >= 0; --k) {
    path[k] = best;
    if (k > 0) best = pass.back[k * w + best];
  }
  return path;
}

}  // namespace headmotion::pitch
