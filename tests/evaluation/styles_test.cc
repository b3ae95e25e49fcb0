// The style measure (evaluation/styles.h): the motion statistics on known signals, the
// nearest-centroid classifier on separable and degenerate samples, and the leave-one-out run
// on real takes of the shared corpus.
#include "headmotion/evaluation/styles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "support/test_support.h"

namespace headmotion::evaluation {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// A nod of `amplitude_deg` at `hz` on the pitch axis, 30 fps, `seconds` long.
AngleSeries Nodding(double amplitude_deg, double hz, double seconds) {
  AngleSeries s;
  s.fps = 30.0;
  const auto n = static_cast<size_t>(seconds * s.fps);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / s.fps;
    const double a = amplitude_deg / 57.29577951308232 * std::sin(kTwoPi * hz * t);
    s.ypr.emplace_back(0.2 * a, a, 0.1 * a);
    s.valid.push_back(1);
  }
  return s;
}

TEST(StyleFeatures, MeasureAmplitudeSpeedAndFrequencyOfASine) {
  const std::vector<double> f = StyleFeatures(Nodding(10.0, 0.8, 20.0), {});
  ASSERT_EQ(f.size(), kStyleFeatureCount);
  ASSERT_EQ(StyleFeatureNames().size(), kStyleFeatureCount);
  // Pitch axis: std of a sine is A / sqrt(2); |v| of A sin(wt) has median A w / sqrt(2).
  EXPECT_NEAR(std::exp(f[4]), 10.0 / std::sqrt(2.0), 0.1);
  EXPECT_NEAR(std::exp(f[5]), 10.0 * kTwoPi * 0.8 / std::sqrt(2.0), 1.0);
  EXPECT_GT(f[6], f[5]);
  EXPECT_NEAR(std::exp(f[7]), 0.8, 0.05);
  EXPECT_NEAR(std::exp(f[3]), 0.8, 0.05);  // Yaw follows the same rhythm.
  // Faster nodding of the same amplitude: same amplitude, higher speed and frequency.
  const std::vector<double> g = StyleFeatures(Nodding(10.0, 1.6, 20.0), {});
  EXPECT_NEAR(g[4], f[4], 0.02);
  EXPECT_NEAR(g[5] - f[5], std::log(2.0), 0.1);
  EXPECT_NEAR(std::exp(g[7]), 1.6, 0.05);
  // Too few valid frames: undefined.
  AngleSeries few = Nodding(10.0, 0.8, 20.0);
  std::fill(few.valid.begin() + 5, few.valid.end(), uint8_t{0});
  for (double v : StyleFeatures(few, {})) EXPECT_TRUE(std::isnan(v));
}

TEST(NearestCentroid, SeparatesClassesAndScalesByTheirSpread) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<std::vector<double>> samples;
  std::vector<std::string> labels;
  // Class a near (0, 0), b near (10, 0); the second feature is noisy (spread 5) and useless.
  for (int i = 0; i < 40; ++i) {
    const bool b = i % 2 == 1;
    samples.push_back({0.3 * noise(rng) + (b ? 10.0 : 0.0), 5.0 * noise(rng)});
    labels.push_back(b ? "b" : "a");
  }
  Result<NearestCentroid> c = NearestCentroid::Fit(samples, labels);
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  EXPECT_EQ(c->classes(), (std::vector<std::string>{"a", "b"}));
  std::vector<double> d;
  EXPECT_EQ(c->Classify({1.0, 12.0}, &d), "a");  // Far along the noisy axis still counts little.
  ASSERT_EQ(d.size(), 2u);
  EXPECT_LT(d[0], d[1]);
  EXPECT_EQ(c->Classify({9.0, -12.0}), "b");
  // One class, or a sample that is not finite: refused.
  EXPECT_FALSE(NearestCentroid::Fit({{1.0}, {2.0}}, {"a", "a"}).ok());
  EXPECT_FALSE(NearestCentroid::Fit({{1.0}, {NAN}}, {"a", "b"}).ok());
  // One sample per class: the overall spread scales.
  Result<NearestCentroid> one = NearestCentroid::Fit({{0.0, 0.0}, {4.0, 0.0}}, {"x", "y"});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->Classify({1.0, 0.0}), "x");
  EXPECT_EQ(one->Classify({3.0, 0.0}), "y");
}

// Real takes: Obama's clip 1 held out; every speaker of the database is a style, and the
// speakers are told apart far above chance.
TEST(RunStyleEvaluation, ClassifiesTheStylesOfAHeldOutTake) {
  if (!testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  EvalRequest request;
  request.manifest = testing::SharedPath("corpus/manifest.json");
  request.holdout = {"styletalk-obama-clip1", "beat2-scott-0-1-1"};
  EvalParams params;
  params.seeds = 2;  // The best path and one variant per style.
  Result<StyleReport> r = RunStyleEvaluation(request, params, {}, {});
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->speakers.size(), 6u);
  EXPECT_EQ(r->seeds, 2);
  // Scott has one take: while it is held out there are five styles.
  EXPECT_EQ(r->runs.size(), 22u);
  int total = 0, right = 0;
  for (size_t i = 0; i < r->speakers.size(); ++i) {
    for (size_t j = 0; j < r->speakers.size(); ++j) total += r->confusion[i][j];
    right += r->confusion[i][i];
  }
  EXPECT_EQ(total, 22);
  EXPECT_NEAR(r->accuracy, right / 22.0, 1e-12);
  EXPECT_GE(right, 12) << StyleReportToMarkdown(*r);  // Chance is about 4.
  std::map<std::pair<std::string, std::string>, std::set<uint64_t>> seeds;
  for (const StyleRun& run : r->runs) {
    if (run.take_id == "beat2-scott-0-1-1") {
      EXPECT_NE(run.requested, "beat-scott");
    }
    EXPECT_EQ(run.distances.size(), run.take_id == "beat2-scott-0-1-1" ? 5u : 6u);
    seeds[{run.take_id, run.requested}].insert(run.seed);
  }
  EXPECT_EQ(seeds.size(), 11u);
  for (const auto& [key, s] : seeds) EXPECT_EQ(s, (std::set<uint64_t>{0, 1})) << key.second;
  EXPECT_EQ(r->recorded_count, 1u);  // Obama's own motion (Scott has no other take).
  const std::string md = StyleReportToMarkdown(*r);
  EXPECT_NE(md.find("| styletalk-obama |"), std::string::npos) << md;
  EXPECT_NE(md.find("The best paths alone (seed 0)"), std::string::npos) << md;
  EXPECT_NE(StyleReportToJson(*r).find("\"confusion\""), std::string::npos);
}

}  // namespace
}  // namespace headmotion::evaluation
