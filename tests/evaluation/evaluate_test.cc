// The evaluation on real corpus takes (a three-take manifest built from the shared corpus)
// and its failure modes.
#include "headmotion/evaluation/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/lsan_fontconfig.h"
#include "support/test_support.h"

namespace headmotion::evaluation {
namespace {

std::string TakeJson(const std::string& id, const std::string& stem, const std::string& extra) {
  const std::string dir = headmotion::testing::SharedPath("corpus/styletalk/");
  return R"({"id": ")" + id + R"(", "speaker": "s", "audio": ")" + dir + stem +
         R"(.wav", "motion": ")" + dir + stem +
         R"(.mat", "motion_format": "3dmm-mat", "options": {"fps": 30, "variable": "coeff",
         "angle_columns": [224, 227], "translation_columns": [254, 257]})" +
         extra + "}";
}

// Three short real takes and a duplicate_of twin of the first.
std::string SmallManifest(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "small_manifest.json";
  headmotion::testing::WriteFile(
      path, R"({"format": "headmotion-corpus", "version": 1, "takes": [)" +
                TakeJson("ffl1", "feifeili_clip1", "") + "," +
                TakeJson("ffl2", "feifeili_clip2_short", "") + "," +
                TakeJson("noem", "KristiNoem", "") + "," +
                TakeJson("ffl1-twin", "feifeili_clip1", R"(, "duplicate_of": "ffl1")") + "]}");
  return path.string();
}

class EvaluateOnCorpus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!headmotion::testing::HaveShared()) return;
    dir_ = new std::filesystem::path(headmotion::testing::TempDir());  // Wiped on every call.
    EvalRequest request;
    request.manifest = SmallManifest(*dir_);
    request.leave_one_out = true;
    request.write_motion_dir = (*dir_ / "eval_motion").string();
    EvalParams params;
    params.seeds = 2;
    Result<EvalReport> r = RunEvaluation(request, params, {});
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    report_ = new EvalReport(std::move(*r));
  }
  static void TearDownTestSuite() {
    delete report_;
    report_ = nullptr;
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
    ASSERT_NE(report_, nullptr);
  }
  static double Summary(const std::string& system, const std::string& metric) {
    const auto& s = SystemNames();
    const auto& m = MetricNames();
    return report_
        ->summary[std::find(s.begin(), s.end(), system) - s.begin()]
                 [std::find(m.begin(), m.end(), metric) - m.begin()]
        .mean;
  }
  static EvalReport* report_;
  static std::filesystem::path* dir_;
};
EvalReport* EvaluateOnCorpus::report_ = nullptr;
std::filesystem::path* EvaluateOnCorpus::dir_ = nullptr;

TEST_F(EvaluateOnCorpus, HoldsOutEveryPrimaryTakeWithoutItsTwin) {
  ASSERT_EQ(report_->takes.size(), 3u);  // The twin is not a primary take.
  for (const TakeEvaluation& t : report_->takes) {
    for (const std::string& id : t.database_takes) EXPECT_NE(id, t.take_id);
    EXPECT_EQ(t.database_takes.size(), 2u) << t.take_id;
    for (const std::string& id : t.mismatched_sources) EXPECT_NE(id, t.take_id);
  }
  // The database for ffl1 holds neither ffl1 nor its twin.
  EXPECT_EQ(report_->takes[0].take_id, "ffl1");
  EXPECT_EQ(report_->takes[0].database_takes, (std::vector<std::string>{"ffl2", "noem"}));
}

TEST_F(EvaluateOnCorpus, ReferenceAndStillHaveTheirKnownValues) {
  // The real motion against itself.
  EXPECT_NEAR(Summary("real", "hellinger_velocity"), 0.0, 1e-6);
  EXPECT_NEAR(Summary("real", "amplitude_ratio"), 1.0, 1e-12);
  EXPECT_NEAR(Summary("real", "coupling_gain"), 1.0, 1e-12);
  EXPECT_NEAR(Summary("mismatched", "coupling_gain"), 0.0, 1e-12);
  // A still head: no amplitude, nothing coupled, far from the real distributions.
  EXPECT_EQ(Summary("still", "amplitude_ratio"), 0.0);
  EXPECT_EQ(Summary("still", "cca"), 0.0);
  EXPECT_GT(Summary("still", "hellinger_velocity"), 0.7);
  EXPECT_TRUE(std::isnan(Summary("still", "variant_distance")));  // One run: deterministic.
  // Segment metrics only for the synthesis.
  EXPECT_TRUE(std::isnan(Summary("noise", "max_segment_share")));
  EXPECT_TRUE(std::isnan(Summary("real", "variant_distance")));
}

TEST_F(EvaluateOnCorpus, SynthesisMetricsAreInRange) {
  for (const std::string s : {"headmotion", "headmotion-greedy", "headmotion-no-stage1"}) {
    const double share = Summary(s, "max_segment_share");
    EXPECT_GT(share, 0.0) << s;
    EXPECT_LE(share, 1.0) << s;
    EXPECT_GT(Summary(s, "segments_per_minute"), 1.0) << s;
    EXPECT_GT(Summary(s, "seam_jerk_p95_ratio"), 0.0) << s;
    EXPECT_GT(Summary(s, "amplitude_ratio"), 0.05) << s;
    const double cca = Summary(s, "cca");
    EXPECT_GT(cca, 0.0) << s;
    EXPECT_LE(cca, 1.0) << s;
    const double h = Summary(s, "hellinger_acceleration");
    EXPECT_GE(h, 0.0) << s;
    EXPECT_LE(h, 1.0) << s;
  }
  // Seeds 0 and 1 of the synthesis differ (a variant), and so do the noise seeds.
  EXPECT_GT(Summary("headmotion", "variant_distance"), 0.0);
  EXPECT_GT(Summary("noise", "variant_distance"), 0.0);
}

TEST_F(EvaluateOnCorpus, WritesEverySystemsMotion) {
  const std::filesystem::path dir = *dir_ / "eval_motion" / "ffl2";
  for (const std::string& s : SystemNames()) {
    EXPECT_TRUE(std::filesystem::exists(dir / (s + ".csv"))) << s;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "headmotion.seed1.csv"));
}

TEST_F(EvaluateOnCorpus, JsonHasTheStableShape) {
  const nlohmann::json j = nlohmann::json::parse(ReportToJson(*report_));
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.size(), 3u);
  ASSERT_TRUE(j["takes"].is_array());
  EXPECT_EQ(j["takes"].size(), 3u);
  ASSERT_TRUE(j["summary"].is_object());
  EXPECT_EQ(j["summary"].size(), SystemNames().size());
  for (const std::string& s : SystemNames()) {
    ASSERT_TRUE(j["summary"].contains(s)) << s;
    for (const std::string& m : MetricNames()) {
      ASSERT_TRUE(j["summary"][s].contains(m)) << s << " " << m;
      const auto& v = j["summary"][s][m];
      EXPECT_TRUE(v["mean"].is_number() || v["mean"].is_null());
      EXPECT_TRUE(v["std"].is_number() || v["std"].is_null());
      ASSERT_TRUE(v["ci95"].is_array()) << s << " " << m;
      ASSERT_EQ(v["ci95"].size(), 2u);
      if (v["mean"].is_number() && v["ci95"][0].is_number()) {
        // The interval of a mean over three takes holds values between their extremes.
        EXPECT_LE(v["ci95"][0].get<double>(), v["ci95"][1].get<double>()) << s << " " << m;
      }
    }
    EXPECT_TRUE(j["takes"][0]["systems"][s]["cca"]["mean"].is_number());
    EXPECT_FALSE(j["takes"][0]["systems"][s]["cca"].contains("ci95"));
  }
  EXPECT_TRUE(j["summary"]["headmotion"]["seam_jerk_p95_ratio"]["mean"].is_number());
  EXPECT_TRUE(j["summary"]["noise"]["seam_jerk_p95_ratio"]["mean"].is_null());
  // headmotion and headmotion-live against the rule, on cca and the pooled gain.
  ASSERT_TRUE(j["differences"].is_array());
  ASSERT_EQ(j["differences"].size(), 4u);
  for (const auto& d : j["differences"]) {
    EXPECT_EQ(d["baseline"], "procedural");
    EXPECT_EQ(d["takes"], 3);
    EXPECT_GE(d["higher_on_takes"].get<int>(), 0);
    EXPECT_LE(d["higher_on_takes"].get<int>(), 3);
  }
  const auto& first = j["differences"][0];
  EXPECT_EQ(first["system"], "headmotion");
  EXPECT_EQ(first["metric"], "cca");
  const double cca_diff = Summary("headmotion", "cca") - Summary("procedural", "cca");
  EXPECT_NEAR(first["mean"].get<double>(), cca_diff, 1e-9);
  EXPECT_LE(first["ci95"][0].get<double>(), cca_diff);
  EXPECT_GE(first["ci95"][1].get<double>(), cca_diff);
}

TEST_F(EvaluateOnCorpus, HoldAndShiftSeparateAStillHeadFromMovingOnes) {
  EXPECT_EQ(Summary("still", "hold_share"), 1.0);
  EXPECT_EQ(Summary("still", "onset_shift_deg"), 0.0);
  // Noise moves all the time; the recorded head rests part of it.
  EXPECT_LT(Summary("noise", "hold_share"), Summary("real", "hold_share"));
  EXPECT_GT(Summary("real", "hold_share"), 0.0);
  EXPECT_GT(Summary("real", "low_frequency_share"), 0.3);
  EXPECT_LE(Summary("real", "low_frequency_share"), 1.0);
  EXPECT_GT(Summary("headmotion", "onset_shift_deg"), 0.5);
}

TEST_F(EvaluateOnCorpus, WritesTheReportFolder) {
  const std::filesystem::path dir = headmotion::testing::TempDir() / "eval_report";
  ASSERT_TRUE(WriteReport(*report_, dir.string()).ok());
  EXPECT_NE(headmotion::testing::ReadFile(dir / "report.md").find("| headmotion |"),
            std::string::npos);
  EXPECT_EQ(headmotion::testing::ReadFile(dir / "angles_ffl1.png").substr(1, 3), "PNG");
  EXPECT_EQ(headmotion::testing::ReadFile(dir / "kinematics_noem.png").substr(1, 3), "PNG");
  // A folder below a regular file cannot be made.
  headmotion::testing::WriteFile(dir / "plain", "x");
  Status bad = WriteReport(*report_, (dir / "plain" / "sub").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kIo);
}

TEST(Evaluate, RejectsBadRequests) {
  EvalRequest request;
  request.manifest = (headmotion::testing::TempDir() / "missing.json").string();
  request.leave_one_out = true;
  EXPECT_FALSE(RunEvaluation(request, {}, {}).ok());
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  request.manifest = SmallManifest(headmotion::testing::TempDir());
  request.leave_one_out = false;
  Result<EvalReport> none = RunEvaluation(request, {}, {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("--holdout"), std::string::npos);
  request.holdout = {"nope"};
  Result<EvalReport> unknown = RunEvaluation(request, {}, {});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("'nope'"), std::string::npos);
  EvalParams params;
  params.seeds = 0;
  request.holdout = {"ffl1"};
  EXPECT_FALSE(RunEvaluation(request, params, {}).ok());
}

}  // namespace
}  // namespace headmotion::evaluation
