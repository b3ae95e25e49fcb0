#include "headmotion/pitch/path_finder.h"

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

float TransitionCost(const PathLattice& lattice, float f1, float f2) {
  bool voiced1 = f1 > 0.0f, voiced2 = f2 > 0.0f;
  if (!voiced1 && !voiced2) return 0.0f;
  if (voiced1 != voiced2) return lattice.voiced_unvoiced_cost;
  return lattice.octave_jump_cost * std::abs(std::log2(f1 / f2));
}

ForwardPass RunForward(const PathLattice& lattice) {
  ForwardPass pass;
  pass.frames = lattice.frames;
  pass.width = lattice.width;
  const size_t w = lattice.width;
  HM_ASSERT(lattice.width <= std::numeric_limits<int8_t>::max());
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  headmotion::internal::AssignLarge(pass.back, lattice.local_score.size(), int8_t{-1});
  if (lattice.frames == 0) return pass;
  std::vector<double> prev(w, kNone), cur(w, kNone);
  for (size_t j = 0; j < w; ++j) {
    if (lattice.frequency_hz[j] >= 0.0f) prev[j] = lattice.local_score[j];
  }
  for (int64_t k = 1; k < lattice.frames; ++k) {
    const size_t before = (k - 1) * w, at = k * w;
    for (size_t j2 = 0; j2 < w; ++j2) {
      cur[j2] = kNone;
      float f2 = lattice.frequency_hz[at + j2];
      if (f2 < 0.0f) continue;
      double best = kNone;
      int best_j1 = -1;
      for (size_t j1 = 0; j1 < w; ++j1) {
        float f1 = lattice.frequency_hz[before + j1];
        if (f1 < 0.0f) continue;
        double value = prev[j1] - TransitionCost(lattice, f1, f2);
        if (value > best) {  // Strict: ties keep the lowest index.
          best = value;
          best_j1 = static_cast<int>(j1);
        }
      }
      cur[j2] = best + lattice.local_score[at + j2];
      pass.back[at + j2] = static_cast<int8_t>(best_j1);
    }
    prev.swap(cur);
  }
  pass.last_score = std::move(prev);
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
