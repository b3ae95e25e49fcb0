// The lattice search (synthesis/path.h): forward pass and backtrack on hand-built lattices,
// checked by brute force, and the transition terms on a synthetic database.
#include "headmotion/synthesis/path.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// --- The lattice search -------------------------------------------------------------------

TEST(Path, ForwardAndBacktrackFindTheCheapestPath) {
  Lattice l;
  l.node = {{1.0, 0.0}, {5.0, 0.0, 1.0}, {0.0, 2.0}};
  // Stage 0 -> 1 (2 x 3) and 1 -> 2 (3 x 2).
  l.transition = {{0.0, 9.0, 0.0, 9.0, 9.0, 9.0}, {0.0, 0.0, 9.0, 0.0, 0.0, 5.0}};
  const ForwardPass f = RunForward(l);
  // Best: 0 -> node 0 (1.0), -> node 2 (1.0 + 0), -> node 0 (0 + 0): total 2.0.
  EXPECT_DOUBLE_EQ(f.cost[2][0], 2.0);
  EXPECT_EQ(Backtrack(f), (std::vector<int>{0, 2, 0}));
  // Brute force agrees.
  double best = 1e9;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 2; ++c) {
        best = std::min(best, l.node[0][a] + l.transition[0][a * 3 + b] + l.node[1][b] +
                                  l.transition[1][b * 2 + c] + l.node[2][c]);
      }
  EXPECT_DOUBLE_EQ(best, 2.0);
}

TEST(Path, TiesGoToTheLowerIndexAndOneStageWorks) {
  Lattice l;
  l.node = {{1.0, 1.0, 1.0}, {2.0, 2.0}};
  l.transition = {std::vector<double>(6, 0.0)};
  EXPECT_EQ(Backtrack(RunForward(l)), (std::vector<int>{0, 0}));
  Lattice one;
  one.node = {{3.0, 1.0, 1.0}};
  EXPECT_EQ(Backtrack(RunForward(one)), (std::vector<int>{1}));
  EXPECT_TRUE(Backtrack(RunForward(Lattice{})).empty());
}

TEST(Path, TransitionTermsRewardConsecutiveAndPenaliseRepeats) {
  const database::Database& db = SyntheticDb();
  PathParams p;
  const database::TakeInfo& alpha = db.take(0);
  const int64_t s = alpha.first_segment;
  const SegmentEnds a = EndsOf(db, s), b = EndsOf(db, s + 1);
  ASSERT_EQ(a.next, s + 1);
  const TransitionTerms t = Transition(a, b, p);
  EXPECT_DOUBLE_EQ(t.consecutive, -p.consecutive_bonus);
  // Consecutive recorded segments join almost seamlessly.
  EXPECT_LT(t.position, 0.2);
  EXPECT_EQ(t.repeat, 0.0);
  // The mirror image of a segment counts as the same recorded segment.
  const database::TakeInfo& mirror = db.take(1);
  ASSERT_TRUE(mirror.mirrored);
  const SegmentEnds m = EndsOf(db, mirror.first_segment);
  EXPECT_EQ(m.source, a.source);
  EXPECT_DOUBLE_EQ(Transition(a, m, p).repeat, p.repeat_penalty);
  EXPECT_DOUBLE_EQ(Transition(a, a, p).repeat, p.repeat_penalty);
}

}  // namespace
}  // namespace headmotion::synthesis
