// The direction options through the built binary: synth and live --style, --style-weight and
// --activity, db info's styles, eval --styles; bad values give one line and no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCli;

int LineCount(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// The 90th percentile of the frame-to-frame angular speed of a motion file (rad/s).
double SpeedP90(const std::string& path) {
  Result<motion::HeadTrack> t = motion::ImportHeadTrack(path, {});
  HM_ASSERT(t.ok());
  std::vector<double> speeds;
  for (int64_t i = 1; i < t->size(); ++i) {
    speeds.push_back(t->rotations[static_cast<size_t>(i)].angularDistance(
                         t->rotations[static_cast<size_t>(i - 1)]) *
                     t->fps);
  }
  std::sort(speeds.begin(), speeds.end());
  return speeds[speeds.size() * 9 / 10];
}

class DirectionCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(HEADMOTION_DEFAULT_DB_FILE)) GTEST_SKIP() << "default database not built";
    if (!testing::HaveShared()) GTEST_SKIP() << "../shared not found";
    dir_ = testing::TempDir();
    speech_ = testing::SharedPath("corpus/styletalk/Obama_clip2.wav");
  }
  fs::path dir_;
  std::string speech_;
};

TEST_F(DirectionCliTest, StyleDrawsOnTheSpeakersTakesOnly) {
  const std::string out = (dir_ / "s.csv").string(), explain = (dir_ / "s.json").string();
  const testing::CommandResult r =
      RunCli({"synth", speech_, "--style", "zeggs-actress", "-o", out, "--explain", explain});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(ReadFile(explain));
  EXPECT_EQ(doc.at("styles"), nlohmann::json({"zeggs-actress"}));
  ASSERT_GT(doc.at("segments").size(), 10u);
  for (const nlohmann::json& s : doc.at("segments")) {
    EXPECT_EQ(s.at("database").at("take").get<std::string>().rfind("zeggs-067-speech-2", 0), 0u)
        << s.at("database").at("take");
    EXPECT_EQ(s.at("segment_cost").at("style"), 0.0);
  }
  // Preferring instead: a weight in the explanation for every segment from another take.
  const testing::CommandResult w =
      RunCli({"synth", speech_, "--style", "zeggs-actress,beat-scott", "--style-weight", "0.2",
              "-o", out, "--explain", explain});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const nlohmann::json pref = nlohmann::json::parse(ReadFile(explain));
  for (const nlohmann::json& s : pref.at("segments")) {
    const std::string take = s.at("database").at("take");
    const bool styled = take.rfind("zeggs", 0) == 0 || take.rfind("beat2-scott", 0) == 0;
    EXPECT_EQ(s.at("segment_cost").at("style"), styled ? 0.0 : 0.2) << take;
  }
}

TEST_F(DirectionCliTest, ActivityChangesHowFastTheHeadMoves) {
  std::vector<double> p90;
  for (const char* a : {"0.25", "1", "2"}) {
    const std::string out = (dir_ / (std::string("a") + a + ".csv")).string();
    const testing::CommandResult r = RunCli({"synth", speech_, "--activity", a, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    p90.push_back(SpeedP90(out));
  }
  EXPECT_LT(p90[0], p90[1]);
  EXPECT_LT(p90[1], p90[2]);
}

TEST_F(DirectionCliTest, BadDirectionGivesOneLineAndNoFile) {
  const std::string out = (dir_ / "bad.bvh").string();
  const testing::CommandResult r = RunCli({"synth", speech_, "--style", "calm", "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(LineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no take has the style 'calm'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the database's styles: beat-scott, styletalk-andrew"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--activity", "0"},
                                               {"--activity", "11"},
                                               {"--style-weight", "-1"},
                                               {"--activity", "fast"}}) {
    std::vector<std::string> cmd = {"synth", speech_, "-o", out};
    cmd.insert(cmd.end(), args.begin(), args.end());
    const testing::CommandResult bad = RunCli(cmd);
    EXPECT_NE(bad.exit_code, 0) << args[0] << " " << args[1];
    EXPECT_FALSE(fs::exists(out));
  }
  const testing::CommandResult live =
      RunCli({"live", speech_, "--style", "calm", "-o", (dir_ / "live.csv").string(), "-q"});
  EXPECT_NE(live.exit_code, 0);
  EXPECT_EQ(LineCount(live.err), 1) << live.err;
  EXPECT_NE(live.err.find("the database's styles:"), std::string::npos) << live.err;
  EXPECT_FALSE(fs::exists(dir_ / "live.csv"));
}

TEST_F(DirectionCliTest, LiveKeepsToTheStyle) {
  const std::string out = (dir_ / "live.csv").string();
  const testing::CommandResult r =
      RunCli({"live", speech_, "--style", "beat-scott", "--activity", "0.5", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Result<motion::HeadTrack> t = motion::ImportHeadTrack(out, {});
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_GT(t->duration_s(), 25.0);
}

TEST_F(DirectionCliTest, DbInfoListsTheStylesWithDurations) {
  const testing::CommandResult r = RunCli({"db", "info", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc.at("styles").size(), 6u);
  EXPECT_EQ(doc.at("styles")[0].at("tag"), "beat-scott");
  EXPECT_NEAR(doc.at("styles")[0].at("audio_s").get<double>(), 64.1, 0.1);
  EXPECT_EQ(doc.at("styles")[4].at("tag"), "styletalk-obama");
  EXPECT_EQ(doc.at("styles")[4].at("recordings"), 2);
  const testing::CommandResult text = RunCli({"db", "info"});
  EXPECT_NE(text.out.find("styles       6"), std::string::npos) << text.out;
}

TEST_F(DirectionCliTest, EvalStylesWritesTheConfusionTable) {
  const fs::path report = dir_ / "styles";
  const testing::CommandResult r =
      RunCli({"eval", testing::SharedPath("corpus/manifest.json"), "--holdout",
              "styletalk-obama-clip1", "--styles", "--seeds", "2", "-o", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(ReadFile(report / "styles.json"));
  ASSERT_EQ(doc.at("speakers").size(), 6u);
  EXPECT_EQ(doc.at("seeds"), 2);
  // Obama has a second take: every speaker is a style, each with seeds 0 and 1.
  ASSERT_EQ(doc.at("runs").size(), 12u);
  int total = 0, diagonal = 0;
  for (size_t i = 0; i < 6; ++i) {
    for (size_t j = 0; j < 6; ++j) total += doc.at("confusion")[i][j].get<int>();
    diagonal += doc.at("confusion")[i][i].get<int>();
  }
  EXPECT_EQ(total, 12);
  EXPECT_NEAR(doc.at("accuracy").get<double>(), diagonal / 12.0, 1e-12);
  EXPECT_NE(ReadFile(report / "styles.md").find("| requested \\ assigned |"), std::string::npos);
  EXPECT_FALSE(fs::exists(report / "report.json"));
}

}  // namespace
}  // namespace headmotion
