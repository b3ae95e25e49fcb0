// headmotion pitch: the Viterbi path through per-frame pitch candidates.
//
// Split as the style guide asks for dynamic programming: a lattice of local scores and the
// transition rule, a forward pass, and a backtrack, each testable on a hand-built lattice.
//
//   PathLattice lattice = BuildLattice(frames, params);   // local scores per candidate
//   ForwardPass pass = RunForward(lattice, params);       // best score into each node
//   std::vector<int> chosen = Backtrack(pass);            // candidate index per frame
//
// Scores are maximised. Local score: voiced candidate strength - octave_cost *
// log2(ceiling / F); unvoiced candidate: its strength. Transition cost between frames:
// 0 (both unvoiced), voiced_unvoiced_cost (a switch), octave_jump_cost * |log2(F1 / F2)|
// (both voiced); both costs are multiplied by 0.01 s / time_step as in Praat, so that the
// path behaves the same at any frame rate. Ties go to the lowest candidate index.
#pragma once

#include <cstdint>
#include <vector>

#include "headmotion/pitch/tracker.h"

namespace headmotion::pitch {

struct PathLattice {
  int64_t frames = 0;
  int width = 0;                      // Nodes per frame (max candidates); unused nodes hold
                                      // frequency -1 and are never chosen.
  std::vector<float> frequency_hz;    // frames x width; 0 = unvoiced node.
  std::vector<float> local_score;     // frames x width.
  float octave_jump_cost = 0.0f;      // Already scaled by the time step.
  float voiced_unvoiced_cost = 0.0f;  // Already scaled by the time step.
};

// What the backtrack needs: the best predecessor of every node (frames x width; -1 in frame 0
// and for unused nodes; width is at most 100, PitchParams::Validate) and the best path score
// ending in each node of the last frame. The scores of earlier frames live only while the
// pass runs (two rows), so that the pass takes one byte per node.
struct ForwardPass {
  int64_t frames = 0;
  int width = 0;
  std::vector<double> last_score;  // width entries: the last frame's nodes.
  std::vector<int8_t> back;
};

// The local score of a candidate (above).
float LocalScore(const Candidate& c, const PitchParams& params);
PathLattice BuildLattice(const std::vector<FrameAnalysis>& frames, const PitchParams& params);
float TransitionCost(const PathLattice& lattice, float f1, float f2);
ForwardPass RunForward(const PathLattice& lattice);
std::vector<int> Backtrack(const ForwardPass& pass);

// RunForward(BuildLattice(frames, params)) fed one frame at a time, in order, so that the
// search can run while later frames are still being analysed: the same back pointers and
// scores (the same step, on the same numbers), holding two frames of the lattice instead of
// all of it.
class ForwardSearch {
 public:
  // A search through `frames` frames; `params` gives the costs and the width.
  ForwardSearch(const PitchParams& params, int64_t frames);

  // The next frame (at most the `frames` of the constructor).
  void Add(const FrameAnalysis& frame);
  int64_t added() const { return added_; }

  // The pass, once every frame has been added; the search is empty after it.
  ForwardPass Finish();

 private:
  PitchParams params_;
  float octave_jump_cost_ = 0.0f, voiced_unvoiced_cost_ = 0.0f;
  int64_t added_ = 0;
  ForwardPass pass_;
  std::vector<float> frequency_, score_;  // The last two frames' nodes.
  std::vector<double> prev_, cur_;        // Best scores into them.
};

}  // namespace headmotion::pitch
