// The motion level (synthesis/level.h): takes normalised to a common amplitude when the
// database is built, and the output scaled to the level predicted from the input's F0 spread.
#include "headmotion/synthesis/level.h"

#include <gtest/gtest.h>

#include <cmath>

#include "headmotion/synthesis/join.h"
#include "headmotion/synthesis/path.h"
#include "synthesis/rotation.h"
#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// `take` with its motion's rotations scaled by `amplitude` (rotation vectors from the identity)
// and its F0's semitone deviations from `base_hz` by `spread`, segmented again.
database::AnalyzedTake LevelTake(database::AnalyzedTake take, const std::string& id,
                                 double amplitude, double spread, double base_hz = 110.0) {
  take.info.id = id;
  take.info.source_id = id;
  for (Eigen::Quaterniond& q : take.motion.rotations) q = ExpRotation(amplitude * LogRotation(q));
  for (pitch::PitchFrame& f : take.pitch.frames) {
    if (f.f0_hz > 0.0) f.f0_hz = base_hz * std::pow(f.f0_hz / base_hz, spread);
  }
  Result<prosody::Segmentation> seg =
      prosody::SegmentPitch(take.pitch, database::BuildParams{}.segmentation);
  HM_ASSERT(seg.ok());
  take.segmentation = std::move(*seg);
  return take;
}

Result<database::Database> AssembleLevelDb(const std::vector<const database::AnalyzedTake*>& takes,
                                           bool normalize = true) {
  database::BuildParams params;
  params.normalize_motion = normalize;
  return database::AssembleDatabase(takes, params, {"level", ""});
}

// The largest rotation-vector difference between two curves, and the largest rotation.
void CompareCurves(const MotionCurve& a, const MotionCurve& b, double& diff, double& size) {
  ASSERT_EQ(a.size(), b.size());
  diff = size = 0.0;
  for (size_t i = 0; i < a.phi.size(); ++i) {
    diff = std::max(diff, (a.phi[i] - b.phi[i]).norm());
    size = std::max(size, a.phi[i].norm());
  }
}

TEST(Level, ATakeRecordedAtTwiceTheAmplitudeGivesTheSameNormalisedMotion) {
  const database::AnalyzedTake base = SyntheticTake("base", 12.0, 0);
  const database::AnalyzedTake quiet = LevelTake(base, "quiet", 0.25, 1.0);
  const database::AnalyzedTake loud = LevelTake(base, "loud", 0.5, 1.0);
  Result<database::Database> db = AssembleLevelDb({&quiet, &loud});
  ASSERT_TRUE(db.ok()) << db.error().ToString();
  ASSERT_TRUE(db->has_levels());
  const database::TakeInfo& q = db->take(0);
  const database::TakeInfo& l = db->take(2);
  ASSERT_EQ(l.id, "loud");
  EXPECT_NEAR(l.level.amplitude_rad / q.level.amplitude_rad, 2.0, 0.02);
  EXPECT_NEAR(l.level.speed_rad_s / q.level.speed_rad_s, 2.0, 0.02);
  EXPECT_NEAR(q.level.gain / l.level.gain, 2.0, 0.02);
  // Both at the geometric mean of the two amplitudes.
  EXPECT_NEAR(q.level.gain * q.level.amplitude_rad,
              std::sqrt(q.level.amplitude_rad * l.level.amplitude_rad), 1e-9);
  EXPECT_EQ(db->take(1).level, q.level);  // The mirrored copy shares its source's level.
  EXPECT_EQ(q.level.f0_spread_st, l.level.f0_spread_st);
  for (int64_t k = 0; k < q.segment_count; ++k) {
    const int64_t a = q.first_segment + k, b = l.first_segment + k;
    const int64_t length = db->segment(static_cast<size_t>(a)).length();
    double diff = 0.0, size = 0.0;
    CompareCurves(SegmentMotion(*db, a, length), SegmentMotion(*db, b, length), diff, size);
    EXPECT_LT(diff, 0.01 * size + 1e-9) << "segment " << k;
    const SegmentEnds ea = EndsOf(*db, a), eb = EndsOf(*db, b);
    EXPECT_LT((ea.end_phi - eb.end_phi).norm(), 0.01 * ea.end_phi.norm() + 1e-6);
    // Velocities over a few frames: within a small part of the normalised speed.
    EXPECT_LT((ea.end_w - eb.end_w).norm(), 0.05 * q.level.gain * q.level.speed_rad_s);
  }
  // Without the normalisation the motion is read as recorded.
  Result<database::Database> raw = AssembleLevelDb({&quiet, &loud}, false);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->take(0).level.gain, 1.0);
  EXPECT_EQ(raw->take(2).level.gain, 1.0);
  EXPECT_EQ(raw->take(2).level.amplitude_rad, l.level.amplitude_rad);
  EXPECT_FALSE(FitLevelModel(*raw).fitted);  // Two takes fit no line.
}

// Four speakers whose motion grows with their F0 spread.
const database::Database& EffortDb() {
  static const database::Database* db = [] {
    static const database::AnalyzedTake base = SyntheticTake("base", 16.0, 0);
    static const database::AnalyzedTake t0 = LevelTake(base, "calm", 0.2, 0.5);
    static const database::AnalyzedTake t1 =
        LevelTake(SyntheticTake("b", 16.0, 1), "mild", 0.35, 0.8, 130.0);
    static const database::AnalyzedTake t2 = LevelTake(base, "lively", 0.6, 1.4);
    static const database::AnalyzedTake t3 =
        LevelTake(SyntheticTake("c", 16.0, 2), "wild", 0.9, 2.0, 150.0);
    Result<database::Database> r = AssembleLevelDb({&t0, &t1, &t2, &t3});
    HM_ASSERT(r.ok());
    return new database::Database(std::move(*r));
  }();
  return *db;
}

TEST(Level, TheOutputScaleFollowsTheInputsF0Spread) {
  const database::Database& db = EffortDb();
  const LevelModel model = FitLevelModel(db);
  ASSERT_TRUE(model.fitted);
  EXPECT_GT(model.slope, 0.0);
  const double step = db.build().params.pitch.time_step_s;
  auto scale_at = [&](double spread_st, double count, const LevelParams& params) {
    // Moments of `count` values spread +-spread_st around 5 semitones.
    prosody::F0Moments m;
    for (int i = 0; i < static_cast<int>(count); ++i) m.Add(5.0 + (i % 2 ? spread_st : -spread_st));
    return LevelScale(model, m, params, step);
  };
  const LevelParams defaults;
  const double many = 10000.0;  // Far more voiced frames than the prior's.
  const double low = scale_at(0.5 * model.mean_spread_st, many, defaults);
  const double mid = scale_at(model.mean_spread_st, many, defaults);
  const double high = scale_at(1.5 * model.mean_spread_st, many, defaults);
  EXPECT_LT(low, mid);
  EXPECT_LT(mid, high);
  EXPECT_NEAR(mid, 1.0, 1e-9);  // The mean spread gets the common level.
  // Never beyond the database's own amplitudes.
  EXPECT_LE(scale_at(100.0, many, defaults), model.max_rad / model.common_rad + 1e-12);
  EXPECT_GE(scale_at(0.0, many, defaults), model.min_rad / model.common_rad - 1e-12);
  // Without the slope, or with nothing heard yet, the common level.
  LevelParams flat;
  flat.effort_weight = 0.0;
  EXPECT_NEAR(scale_at(1.5 * model.mean_spread_st, many, flat), 1.0, 1e-9);
  EXPECT_NEAR(scale_at(1.5 * model.mean_spread_st, 0.0, defaults), 1.0, 1e-9);
  // A few voiced frames move it only part of the way.
  const double few = scale_at(1.5 * model.mean_spread_st, defaults.prior_voiced_s / step, defaults);
  EXPECT_GT(few, 1.0);
  EXPECT_LT(few, high);
}

TEST(Level, LivelierSpeechMovesTheSynthesisedHeadFurther) {
  const database::Database& db = EffortDb();
  auto rms_angle = [&](double spread, double& scale) {
    database::AnalyzedTake t = LevelTake(SyntheticTake("in", 16.0, 3), "in", 1.0, spread);
    Result<InputAnalysis> in = AnalyzeInputPitch(std::move(t.pitch), db);
    HM_ASSERT(in.ok());
    in->duration_s = 16.0;
    Result<SynthesisResult> r = Synthesize(*in, db, SynthesisParams{});
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    scale = r->explanation.level_scale;
    double sum = 0.0;
    for (const Eigen::Quaterniond& q : r->motion.rotations) sum += std::pow(AngleOf(q), 2);
    return std::sqrt(sum / static_cast<double>(r->motion.size()));
  };
  double calm_scale = 0.0, lively_scale = 0.0;
  const double calm = rms_angle(0.5, calm_scale);
  const double lively = rms_angle(2.0, lively_scale);
  EXPECT_LT(calm_scale, 1.0);
  EXPECT_GT(lively_scale, 1.0);
  EXPECT_GT(lively, 1.5 * calm);
  // The same input with the slope off: the scale is 1.
  database::AnalyzedTake t = LevelTake(SyntheticTake("in", 16.0, 3), "in", 1.0, 2.0);
  Result<InputAnalysis> in = AnalyzeInputPitch(std::move(t.pitch), db);
  ASSERT_TRUE(in.ok());
  in->duration_s = 16.0;
  SynthesisParams flat;
  flat.level.effort_weight = 0.0;
  Result<SynthesisResult> r = Synthesize(*in, db, flat);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->explanation.level_scale, 1.0, 1e-9);
}

}  // namespace
}  // namespace headmotion::synthesis
