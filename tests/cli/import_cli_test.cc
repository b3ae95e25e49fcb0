#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

using testing::CommandResult;
using testing::HaveShared;
using testing::ReadFile;
using testing::RunCli;
using testing::SharedPath;
using testing::TempDir;
using testing::WriteFile;

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

const char* kTinyBvh =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n\tJOINT Head\n\t{\n\t\tOFFSET 0 60 0\n\t\tCHANNELS 3 "
    "Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 20 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.04\n"
    "0 90 0 0 0 0 0 0 0\n0 90 0 0 0 0 0 5 0\n0 90 0 0 0 0 0 10 0\n";

TEST(ImportCliTest, BeatWithoutFrameTimeExplainsTheMismatchAndWritesNothing) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string in = SharedPath("corpus/beat/2_scott_0_1_1.bvh");
  const std::string out = (TempDir() / "beat.csv").string();
  CommandResult r = RunCli({"import", in, "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(in), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("7669"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--frame-time 0.0666667"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // Nothing else left in the folder either (no temporary file).
  EXPECT_TRUE(std::filesystem::is_empty(std::filesystem::path(out).parent_path()));
}

TEST(ImportCliTest, BeatWithFrameTimeImports) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string out = (TempDir() / "beat.csv").string();
  CommandResult r = RunCli({"import", SharedPath("corpus/beat/2_scott_0_1_1.bvh"), "--frame-time",
                            "0.0666667", "--reference", "Spine3", "--head", "Head", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos);  // The mismatch is still mentioned.
  std::string csv = ReadFile(out);
  EXPECT_EQ(Lines(csv), 958);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,tx_m,ty_m,tz_m");
  Result<motion::HeadTrack> track = motion::ReadHeadTrackCsv(out);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_NEAR(track->fps, 1.0 / 0.0666667, 1e-6);
  EXPECT_EQ(track->size(), 957);
}

TEST(ImportCliTest, ZeggsImportsAndInspects) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string in = SharedPath("corpus/zeggs/067_Speech_2_x_1_0.bvh");
  const std::string out = (TempDir() / "zeggs.csv").string();
  CommandResult r = RunCli({"import", in, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("2065 frames"), std::string::npos) << r.out;
  Result<motion::HeadTrack> track = motion::ReadHeadTrackCsv(out);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_NEAR(track->fps, 30.0, 1e-6);
  EXPECT_EQ(track->size(), 2065);

  r = RunCli({"inspect", in});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* part :
       {"format:   bvh", "frames:   2065", "fps:      30", "duration: 68.8333", "Head*", "HeadEnd*",
        "Spine3,", "gaps:     0", "yaw", "pitch", "roll", "relative to joint Spine3"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find("Neck*"), std::string::npos);
}

TEST(ImportCliTest, InspectBeatShowsTheMismatchNoteAndTheRanges) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  CommandResult r = RunCli({"inspect", SharedPath("corpus/beat/2_scott_0_1_1.bvh")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* part : {"frames:   957", "header says Frames: 7669", "--frame-time 0.0666667",
                           "head rotation (degrees)", "Head*"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
  r = RunCli({"inspect", SharedPath("corpus/beat/2_scott_0_1_1.bvh"), "--frame-time", "0.0666667"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fps:      15"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration: 63.8"), std::string::npos) << r.out;
}

TEST(ImportCliTest, InspectJsonHoldsWhatTheTextShows) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  const std::string take = SharedPath("corpus/beat/2_scott_0_1_1.bvh");
  CommandResult r = RunCli({"inspect", take, "--frame-time", "0.0666667", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["file"], take);
  EXPECT_EQ(doc["format"], "bvh");
  EXPECT_EQ(doc["frames"], 957);
  EXPECT_NEAR(doc["fps"].get<double>(), 15.0, 1e-3);
  EXPECT_NEAR(doc["duration_s"].get<double>(), 63.8, 0.05);
  // Every joint is listed once, Head among the head candidates and marked so.
  bool head = false;
  for (const nlohmann::json& item : doc["items"]) {
    if (item["name"] == "Head") head = item["head"].get<bool>();
  }
  EXPECT_TRUE(head) << doc["items"].dump();
  EXPECT_NE(std::find(doc["head_candidates"].begin(), doc["head_candidates"].end(), "Head"),
            doc["head_candidates"].end());
  // The ranges are the text report's, in degrees, min <= max, a positive spread.
  CommandResult text = RunCli({"inspect", take, "--frame-time", "0.0666667"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const char* axis : {"yaw", "pitch", "roll"}) {
    const nlohmann::json& a = doc["head_rotation_deg"][axis];
    EXPECT_LE(a["min"].get<double>(), a["max"].get<double>()) << axis;
    EXPECT_GT(a["std"].get<double>(), 0.0) << axis;
    char row[64];
    std::snprintf(row, sizeof row, "%.2f", a["max"].get<double>());
    EXPECT_NE(text.out.find(row), std::string::npos) << axis << " max " << row << "\n" << text.out;
  }
  EXPECT_EQ(doc["gap_frames"], 0);
  EXPECT_TRUE(doc["notes"].is_array());

  // A file that cannot be inspected gives the one error line and no JSON.
  r = RunCli({"inspect", "/nonexistent/take.bvh", "--json"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("/nonexistent/take.bvh"), std::string::npos) << r.err;
}

TEST(ImportCliTest, WritesToStdout) {
  auto dir = TempDir();
  WriteFile(dir / "tiny.bvh", kTinyBvh);
  CommandResult r = RunCli({"import", (dir / "tiny.bvh").string(), "-o", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out), 4);
  EXPECT_EQ(r.out.rfind("time_s,qw", 0), 0u);
}

TEST(ImportCliTest, ErrorsNameTheFileAndTheReason) {
  auto dir = TempDir();
  const std::string out = (dir / "out.csv").string();
  struct Case {
    std::vector<std::string> args;
    std::string file;    // Must appear in the error line.
    std::string reason;  // Likewise.
  };
  WriteFile(dir / "notes.txt", "just some text\n");
  WriteFile(dir / "table.csv", "a,b,c\n1,2,3\n");
  std::string tiny = kTinyBvh;
  WriteFile(dir / "cut.bvh", tiny.substr(0, tiny.size() - 7));
  WriteFile(dir / "tiny.bvh", tiny);
  const std::string missing = (dir / "absent.bvh").string();
  const std::vector<Case> cases = {
      {{"import", missing, "-o", out}, missing, "no such file"},
      {{"inspect", missing}, missing, "no such file"},
      {{"import", dir.string(), "-o", out}, dir.string(), "is a directory"},
      {{"inspect", (dir / "notes.txt").string()}, "notes.txt", "cannot tell the motion format"},
      {{"import", (dir / "table.csv").string(), "-o", out}, "table.csv", "HeadYaw"},
      {{"import", (dir / "cut.bvh").string(), "-o", out}, "cut.bvh", "line 21"},
      {{"import", (dir / "tiny.bvh").string(), "--head", "Nose", "-o", out},
       "tiny.bvh",
       "no joint named 'Nose'"},
      {{"import", (dir / "tiny.bvh").string(), "--format", "vrml", "-o", out}, "", "vrml"},
      {{"import", (dir / "tiny.bvh").string(), "--frame-time", "-1", "-o", out},
       "",
       "--frame-time"},
      {{"import", (dir / "tiny.bvh").string(), "-o", (dir / "no" / "x.csv").string()},
       "x.csv",
       "does not exist"},
  };
  for (const Case& c : cases) {
    CommandResult r = RunCli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args[1];
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("headmotion: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << r.err;
  }
  // -o is required.
  CommandResult r = RunCli({"import", (dir / "tiny.bvh").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("output"), std::string::npos) << r.err;
}

TEST(ImportCliTest, FailedImportLeavesAnExistingOutputUntouched) {
  auto dir = TempDir();
  const std::string out = (dir / "out.csv").string();
  WriteFile(out, "previous\n");
  std::string tiny = kTinyBvh;
  WriteFile(dir / "cut.bvh", tiny.substr(0, tiny.size() - 3));
  CommandResult r = RunCli({"import", (dir / "cut.bvh").string(), "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(ReadFile(out), "previous\n");
  r = RunCli({"import", (dir / "cut.bvh").string(), "--frame-time", "0.04", "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(ReadFile(out), "previous\n");
  size_t entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 2u);  // cut.bvh and out.csv: no temporary left behind.
}

// Hostile files: each fails in one line that names the true reason, or (line endings of
// other platforms) imports.
TEST(ImportCliTest, LineEndingsRatesAndNodeCyclesOfHostileFiles) {
  const auto dir = TempDir();
  std::string cr = kTinyBvh;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  WriteFile(dir / "cr.bvh", cr);
  CommandResult ok = RunCli({"import", (dir / "cr.bvh").string(), "-o", (dir / "cr.csv").string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("imported 3 frames (25 fps"), std::string::npos) << ok.out;

  std::string huge = kTinyBvh;
  huge.replace(huge.find("0.04"), 4, "1e300");
  WriteFile(dir / "huge.bvh", huge);
  CommandResult r = RunCli({"import", (dir / "huge.bvh").string(), "-o", (dir / "h.csv").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("line 18"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plausible frame times 0.0001 to 10 s"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "h.csv"));

  r = RunCli(
      {"import", (dir / "cr.bvh").string(), "--fps", "1e-300", "-o", (dir / "f.csv").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("option fps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1e-300 fps is outside the plausible frame rates 0.1 to 10000 fps"),
            std::string::npos)
      << r.err;

  // A glTF whose head node lists its parent as a child.
  r = RunCli({"import", (dir / "cr.bvh").string(), "-o", (dir / "t.gltf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json gltf = nlohmann::json::parse(ReadFile(dir / "t.gltf"));
  for (auto& node : gltf["nodes"]) {
    if (node.value("name", "") == "head") node["children"] = {0};
  }
  WriteFile(dir / "cycle.gltf", gltf.dump());
  r = RunCli({"inspect", (dir / "cycle.gltf").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("is its own ancestor"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace headmotion

namespace headmotion {
namespace {

TEST(ImportCliManifestTest, ImportsATakeOfTheSharedCorpus) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  auto dir = testing::TempDir();
  std::string manifest = testing::SharedPath("corpus/manifest.json");
  auto out = (dir / "take.csv").string();
  // The BEAT BVH take needs the manifest's frame-time override; --take applies it.
  auto r = testing::RunCli({"import", manifest, "--take", "beat-scott-0-1-1-bvh", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string csv = testing::ReadFile(out);
  EXPECT_EQ(csv.rfind("time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 958);  // Header + 957 frames.
  const std::string out2 = (dir / "take2.csv").string();
  auto missing = testing::RunCli({"import", manifest, "--take", "nope", "-o", out2});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("no take 'nope'"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(out2));
}

}  // namespace
}  // namespace headmotion
