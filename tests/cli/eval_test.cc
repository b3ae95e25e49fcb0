// `headmotion eval`: bad inputs give one clear line and a non-zero exit; a run writes the
// report folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "support/test_support.h"

namespace {

using headmotion::testing::RunCli;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(EvalCli, MissingManifestIsOneLine) {
  const auto r = RunCli({"eval", (TempDir() / "no_such.json").string(), "--leave-one-out", "-o",
                         (TempDir() / "eval_cli_missing").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no_such.json"), std::string::npos) << r.err;
}

TEST(EvalCli, UnknownHoldoutIsOneLine) {
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  const auto r = RunCli({"eval", SharedPath("corpus/manifest.json"), "--holdout", "no-such-take",
                         "-o", (TempDir() / "eval_cli_unknown").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no-such-take"), std::string::npos) << r.err;
}

TEST(EvalCli, UnwritableReportFolderIsOneLine) {
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  const auto file = TempDir() / "eval_cli_plain_file";
  headmotion::testing::WriteFile(file, "x");
  const auto r = RunCli({"eval", SharedPath("corpus/manifest.json"), "--holdout",
                         "styletalk-feifeili-clip1", "-o", (file / "report").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("report folder"), std::string::npos) << r.err;
}

TEST(EvalCli, ABadSynthesisParamIsOneLineAndLeavesNoReportFolder) {
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  const auto dir = TempDir() / "eval_cli_bad_param";
  std::filesystem::remove_all(dir);
  const auto r = RunCli({"eval", SharedPath("corpus/manifest.json"), "--holdout",
                         "styletalk-feifeili-clip1", "--styles", "--synthesis-param",
                         "direction.style_contour_weight=2", "-o", dir.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("direction.style_contour_weight"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// A run that fails once it has started (here: no take held out) removes the report folder
// it made, and the folder above it that it made for it, but not a folder that was there.
TEST(EvalCli, NoHoldoutIsOneLineAndLeavesNoReportFolder) {
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  const auto parent = TempDir() / "eval_cli_none";
  std::filesystem::remove_all(parent);
  const auto r =
      RunCli({"eval", SharedPath("corpus/manifest.json"), "-o", (parent / "report").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(parent));
  std::filesystem::create_directories(parent);
  const auto again = RunCli({"eval", SharedPath("corpus/manifest.json"), "-o", parent.string()});
  EXPECT_NE(again.exit_code, 0);
  EXPECT_TRUE(std::filesystem::is_directory(parent));
}

TEST(EvalCli, HoldoutWritesTheReport) {
  if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "no shared corpus";
  const auto dir = TempDir() / "eval_cli_report";
  const auto r = RunCli({"eval", SharedPath("corpus/manifest.json"), "--holdout",
                         "styletalk-feifeili-clip1", "--seeds", "1", "-o", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = headmotion::testing::ReadFile(dir / "report.json");
  EXPECT_NE(json.find("\"summary\""), std::string::npos);
  EXPECT_NE(json.find("\"headmotion-no-stage1\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "report.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "angles_styletalk-feifeili-clip1.png"));
}

}  // namespace
