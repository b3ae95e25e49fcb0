// Joining (synthesis/join.h): segment motion, idle sway and recorded runs on a synthetic
// database.
#include "headmotion/synthesis/join.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "synthesis/rotation.h"
#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// --- Joining ------------------------------------------------------------------------------

TEST(Join, SegmentMotionKeepsEndsAndResamples) {
  const database::Database& db = SyntheticDb();
  const int64_t s = db.take(0).first_segment + 2;
  const database::SegmentRecord rec = db.segment(static_cast<size_t>(s));
  const MotionCurve same = SegmentMotion(db, s, rec.length());
  const MotionCurve longer = SegmentMotion(db, s, rec.length() * 2);
  const Eigen::Quaterniond n = db.take(0).neutral.rotation.cast<double>();
  EXPECT_LT(
      (same.phi.front() - RelativeTo(db.pose(0, rec.begin).rotation.cast<double>(), n)).norm(),
      1e-6);
  EXPECT_LT((longer.phi.back() - same.phi.back()).norm(), 1e-9);
  EXPECT_LT((longer.phi.front() - same.phi.front()).norm(), 1e-9);
  EXPECT_EQ(longer.size(), rec.length() * 2);
}

TEST(Join, IdleMotionSwaysGentlyAndIsDeterministic) {
  const database::Database& db = SyntheticDb();
  JoinParams p;
  const MotionCurve a = IdleMotion(db, 2400, 0.0, p, 7);
  const MotionCurve b = IdleMotion(db, 2400, 0.0, p, 7);
  const MotionCurve c = IdleMotion(db, 2400, 0.0, p, 8);
  ASSERT_EQ(a.size(), 2400);
  double max_angle = 0.0, max_step = 0.0, moved = 0.0;
  for (int64_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.phi[i], b.phi[i]);
    max_angle = std::max(max_angle, a.phi[i].norm());
    if (i > 0) max_step = std::max(max_step, (a.phi[i] - a.phi[i - 1]).norm());
    moved = std::max(moved, (a.phi[i] - c.phi[i]).norm());
  }
  EXPECT_GT(max_angle, 0.01);       // Not frozen.
  EXPECT_LT(max_angle, 0.3 * 0.7);  // Below the recorded amplitude (0.3 rad yaw, scaled).
  EXPECT_LT(max_step, 0.004);       // Slow: < 0.5 rad/s at 120 Hz.
  EXPECT_GT(moved, 1e-3);           // Another seed, other sway.
}

TEST(Join, RecordedRunStopsAtTheLimitAndTheTakeEnds) {
  const database::Database& db = SyntheticDb();
  const int64_t frames = db.take(0).frame_count;
  EXPECT_EQ(RecordedRun(db, 0, 0, -1, 50), 0);
  EXPECT_EQ(RecordedRun(db, 0, frames, +1, 50), 0);
  EXPECT_EQ(RecordedRun(db, 0, frames - 10, +1, 50), 10);
  EXPECT_EQ(RecordedRun(db, 0, 10, -1, 50), 10);
  EXPECT_EQ(RecordedRun(db, 0, 100, +1, 7), 7);
}

}  // namespace
}  // namespace headmotion::synthesis
