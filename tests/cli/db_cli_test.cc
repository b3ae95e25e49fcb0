// The `headmotion db build` and `headmotion db info` contract, through the built binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCli;
using testing::TempDir;

// A real corpus manifest with every take but two left out, for speed.
std::vector<std::string> SmallBuild(const std::string& output) {
  std::vector<std::string> args = {"db", "build", testing::SharedPath("corpus/manifest.json"), "-o",
                                   output};
  for (const char* id : {"zeggs-067-speech-2", "styletalk-kristinoem", "styletalk-obama-clip1",
                         "styletalk-obama-clip2", "styletalk-andrew-clip-1",
                         "styletalk-andrew-clip-2", "styletalk-feifeili-clip2-short"}) {
    args.push_back("--exclude");
    args.push_back(id);
  }
  return args;
}

TEST(DbCliTest, BuildsAndDescribesADatabase) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  const std::string db = (TempDir() / "small.hmdb").string();
  testing::CommandResult built = RunCli(SmallBuild(db));
  ASSERT_EQ(built.exit_code, 0) << built.err;
  EXPECT_NE(built.out.find("4 takes"), std::string::npos) << built.out;
  EXPECT_NE(built.err.find("note: beat-scott-0-1-1-bvh: skipped, a duplicate of beat2-scott-0-1-1"),
            std::string::npos)
      << built.err;
  ASSERT_TRUE(fs::exists(db));

  testing::CommandResult info = RunCli({"db", "info", db});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* expected : {"takes        4 (2 recordings, each also mirrored)",
                               "speakers     2", "beat2-scott-0-1-1~mirror",
                               "styletalk-feifeili-clip1", "motion range", "segments     mean"}) {
    EXPECT_NE(info.out.find(expected), std::string::npos) << expected << "\n" << info.out;
  }
  testing::CommandResult json = RunCli({"db", "info", db, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  nlohmann::json doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["takes"], 4);
  EXPECT_EQ(doc["per_take"].size(), 4u);
  EXPECT_GT(doc["segments"].get<int>(), 50);
  EXPECT_LT(doc["angle_range_deg"]["yaw"][0].get<double>(), 0.0);
}

TEST(DbCliTest, OneTakeBuildsTheSameBytesOnAnyNumberOfThreads) {
  // With one take (and its mirror) left, the take's pitch analysis gets the threads.
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  std::string reference;
  for (const char* jobs : {"1", "2"}) {
    const std::string db = (TempDir() / (std::string("one-") + jobs + ".hmdb")).string();
    std::vector<std::string> args = SmallBuild(db);
    args.insert(args.end(), {"--exclude", "styletalk-feifeili-clip1", "--jobs", jobs});
    testing::CommandResult built = RunCli(args);
    ASSERT_EQ(built.exit_code, 0) << built.err;
    EXPECT_NE(built.out.find("2 takes"), std::string::npos) << built.out;
    if (reference.empty()) {
      reference = ReadFile(db);
      EXPECT_FALSE(reference.empty());
    } else {
      EXPECT_EQ(ReadFile(db), reference) << "--jobs " << jobs;
    }
  }
}

TEST(DbCliTest, BadInputGivesOneLineAndNoFile) {
  const fs::path dir = TempDir();
  const std::string out = (dir / "out.hmdb").string();
  testing::CommandResult missing = RunCli({"db", "build", (dir / "none.json").string(), "-o", out});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_FALSE(fs::exists(out));

  // A manifest whose take's audio is not audio.
  testing::WriteFile((dir / "bad.wav").string(), "not audio at all");
  testing::WriteFile((dir / "m.bvh").string(), "HIERARCHY\n");
  testing::WriteFile(
      (dir / "manifest.json").string(),
      R"({"format": "headmotion-corpus", "version": 1, "takes": [{"id": "t", "speaker": "s",
          "audio": "bad.wav", "motion": "m.bvh", "motion_format": "bvh"}]})");
  testing::CommandResult bad = RunCli({"db", "build", (dir / "manifest.json").string(), "-o", out});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(out));

  // Not a database; a corrupted one; a directory.
  testing::WriteFile((dir / "text.hmdb").string(), "hello");
  for (const std::string& path :
       {(dir / "text.hmdb").string(), dir.string(), (dir / "absent.hmdb").string()}) {
    testing::CommandResult info = RunCli({"db", "info", path});
    EXPECT_NE(info.exit_code, 0) << path;
    EXPECT_NE(info.err.find(path), std::string::npos) << info.err;
    EXPECT_EQ(std::count(info.err.begin(), info.err.end(), '\n'), 1) << info.err;
    EXPECT_TRUE(info.out.empty());
  }
}

TEST(DbCliTest, CorruptedDatabaseIsRefused) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  const fs::path dir = TempDir();
  const std::string db = (dir / "small.hmdb").string();
  ASSERT_EQ(RunCli(SmallBuild(db)).exit_code, 0);
  std::string bytes = ReadFile(db);
  bytes[bytes.size() / 3] = static_cast<char>(bytes[bytes.size() / 3] ^ 0x01);
  testing::WriteFile(db, bytes);
  testing::CommandResult info = RunCli({"db", "info", db});
  EXPECT_NE(info.exit_code, 0);
  EXPECT_NE(info.err.find("checksum"), std::string::npos) << info.err;
  // An unwritable output path.
  std::vector<std::string> args = SmallBuild((dir / "no" / "such" / "dir" / "x.hmdb").string());
  testing::CommandResult unwritable = RunCli(args);
  EXPECT_NE(unwritable.exit_code, 0);
  EXPECT_EQ(std::count(unwritable.err.begin(), unwritable.err.end(), '\n'), 1) << unwritable.err;
}

TEST(DbCliTest, DefaultDatabaseIsBuiltBesideTheBinary) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  testing::CommandResult info = RunCli({"db", "info"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("default.hmdb"), std::string::npos);
  EXPECT_NE(info.out.find("zeggs-067-speech-2~mirror"), std::string::npos);
  EXPECT_EQ(info.out.find("beat-scott-0-1-1-bvh"), std::string::npos);
}

}  // namespace
}  // namespace headmotion
