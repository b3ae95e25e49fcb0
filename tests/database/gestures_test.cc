// Gestures (database/gestures.h): the detector on made shapes, one case per kind and per
// near miss, and the labels the builder stored for the default database's real takes.
#include "headmotion/database/gestures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "headmotion/database/database.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"

namespace headmotion::database {
namespace {

constexpr double kStep = 1.0 / 120.0;

// `seconds` of motion; axis `axis` follows f(t).
template <typename F>
std::vector<Eigen::Vector3d> Motion(double seconds, int axis, F f) {
  std::vector<Eigen::Vector3d> phi;
  for (int i = 0; i * kStep < seconds; ++i) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v[axis] = f(i * kStep);
    phi.push_back(v);
  }
  return phi;
}

double Bump(double t, double centre, double width) {
  const double u = (t - centre) / width;
  return std::exp(-0.5 * u * u);
}

TEST(FindGesture, ANodIsADownwardPitchPeakWithItsFrame) {
  const double a = 4.0 * testing::kRadiansPerDegree;
  const auto phi = Motion(1.2, 0, [&](double t) { return a * Bump(t, 0.6, 0.08); });
  const Gesture g = FindGesture(GestureKind::kNod, phi, kStep, 0, 1000);
  EXPECT_EQ(g.kind, GestureKind::kNod);
  EXPECT_NEAR(static_cast<double>(g.peak) * kStep, 0.6, 0.01);
  EXPECT_NEAR(g.amplitude_rad, a, 0.1 * a);
  EXPECT_GT(g.clarity, 1.0);
  // The face going up is no nod; nor is the same bump when the peak must lie elsewhere.
  const auto up = Motion(1.2, 0, [&](double t) { return -a * Bump(t, 0.6, 0.08); });
  EXPECT_EQ(FindGesture(GestureKind::kNod, up, kStep, 0, 1000).kind, GestureKind::kNone);
  EXPECT_EQ(FindGesture(GestureKind::kNod, phi, kStep, 0, 50).kind, GestureKind::kNone);
  // Nor is a slow lean (the swing takes longer than nod_half_s) or a tiny dip.
  const auto slow = Motion(3.0, 0, [&](double t) { return a * Bump(t, 1.5, 0.8); });
  EXPECT_EQ(FindGesture(GestureKind::kNod, slow, kStep, 0, 1000).kind, GestureKind::kNone);
  const auto tiny = Motion(1.2, 0, [&](double t) { return 0.2 * a * Bump(t, 0.6, 0.08); });
  EXPECT_EQ(FindGesture(GestureKind::kNod, tiny, kStep, 0, 1000).kind, GestureKind::kNone);
}

TEST(FindGesture, AShakeIsAYawOscillationAndATiltARollExcursionEitherWay) {
  const double a = 5.0 * testing::kRadiansPerDegree;
  const auto shake = Motion(1.5, 1, [&](double t) {
    return t > 0.25 && t < 1.25 ? a * std::sin(2.0 * M_PI * 2.0 * (t - 0.25)) : 0.0;
  });
  const Gesture s = FindGesture(GestureKind::kShake, shake, kStep, 0, 1000);
  EXPECT_EQ(s.kind, GestureKind::kShake);
  EXPECT_NEAR(s.amplitude_rad, 2.0 * a, 0.5 * a);
  // One turn and back is a turn, not a shake; it is no nod either (the wrong axis).
  const auto turn = Motion(1.5, 1, [&](double t) { return a * Bump(t, 0.7, 0.1); });
  EXPECT_EQ(FindGesture(GestureKind::kShake, turn, kStep, 0, 1000).kind, GestureKind::kNone);
  EXPECT_EQ(FindGesture(GestureKind::kNod, turn, kStep, 0, 1000).kind, GestureKind::kNone);
  for (double side : {1.0, -1.0}) {
    const auto tilt = Motion(1.4, 2, [&](double t) { return side * a * Bump(t, 0.7, 0.15); });
    const Gesture g = FindGesture(GestureKind::kTilt, tilt, kStep, 0, 1000);
    EXPECT_EQ(g.kind, GestureKind::kTilt) << side;
    EXPECT_NEAR(static_cast<double>(g.peak) * kStep, 0.7, 0.02);
    EXPECT_EQ(LabelGesture(tilt, kStep).kind, GestureKind::kTilt);
  }
  EXPECT_EQ(LabelGesture(shake, kStep).kind, GestureKind::kShake);
  EXPECT_EQ(LabelGesture(Motion(1.0, 0, [](double) { return 0.01; }), kStep).kind,
            GestureKind::kNone);
  EXPECT_EQ(FindGesture(GestureKind::kNod, {}, kStep, 0, 10).kind, GestureKind::kNone);
}

// The builder's labels on the real takes: every kind occurs, each label is found again by the
// detector in the segment's recorded motion at its stored peak, and segments with gaps have
// none.
TEST(GestureLabels, TheDefaultDatabasesTakesHoldNodsShakesAndTilts) {
  const Database* db = synthesis::DefaultDatabaseOrNull();
  if (db == nullptr) GTEST_SKIP() << "default database not built";
  ASSERT_TRUE(db->has_gestures());
  int64_t count[kGestureKindCount] = {};
  int64_t usable = 0;
  for (size_t s = 0; s < db->segment_count(); ++s) {
    const SegmentRecord rec = db->segment(s);
    const Gesture g = db->gesture(s);
    ++count[static_cast<size_t>(g.kind)];
    if (!rec.usable()) {
      EXPECT_EQ(g.kind, GestureKind::kNone);
      continue;
    }
    ++usable;
    if (g.kind == GestureKind::kNone || s % 7 != 0) continue;
    std::vector<Eigen::Vector3d> phi;
    const auto take = static_cast<size_t>(rec.take);
    const Eigen::Quaterniond n = db->take(take).neutral.rotation.cast<double>().conjugate();
    for (int64_t i = rec.begin; i < rec.end; ++i) {
      Eigen::Quaterniond d = db->pose(take, i).rotation.cast<double>() * n;
      if (d.w() < 0.0) d.coeffs() = -d.coeffs();
      const Eigen::AngleAxisd aa(d.normalized());
      phi.push_back(aa.axis() * aa.angle());
    }
    const Gesture again = FindGesture(g.kind, phi, db->take(take).frame_step_s, g.peak, g.peak + 1);
    EXPECT_EQ(again.kind, g.kind) << "segment " << s;
    EXPECT_NEAR(again.amplitude_rad, g.amplitude_rad, 1e-4) << "segment " << s;
  }
  for (GestureKind k : {GestureKind::kNod, GestureKind::kShake, GestureKind::kTilt}) {
    EXPECT_GE(count[static_cast<size_t>(k)], 5) << GestureName(k);
  }
  // Gestures are moments, not the whole of the motion.
  EXPECT_LT(count[1] + count[2] + count[3], usable);
}

}  // namespace
}  // namespace headmotion::database
