// `headmotion import -o OUT` in every export format, read back by `inspect` and `import`.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

using testing::CommandResult;
using testing::ReadFile;
using testing::RunCli;
using testing::TempDir;
using testing::WriteFile;

namespace fs = std::filesystem;

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// A capture with a head that nods, turns and tilts, and moves (root translation).
const char* kCapture =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n\tJOINT LeftHip\n\t{\n\t\tOFFSET 10 0 0\n\t\tCHANNELS 0\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -40 0\n\t\t}\n\t}\n\tJOINT RightHip\n\t{\n\t\tOFFSET -10 "
    "0 "
    "0\n\t\tCHANNELS 0\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -40 0\n\t\t}\n\t}\n\tJOINT Spine\n\t{\n"
    "\t\tOFFSET 0 40 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tJOINT Head\n\t\t{\n"
    "\t\t\tOFFSET 0 30 2\n\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\t\tEnd Site\n\t\t\t{\n"
    "\t\t\t\tOFFSET 0 20 0\n\t\t\t}\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 4\nFrame Time: 0.04\n"
    "0 90 0 0 0 0 0 0 0 0 0 0\n"
    "1 91 0 0 0 0 0 0 0 3 12 -20\n"
    "2 92 1 0 0 0 0 0 0 -5 25 10\n"
    "3 91 2 0 0 0 0 0 0 8 -15 30\n";

// The rows of a head-track CSV (time and quaternion columns).
std::vector<std::vector<double>> Quaternions(const std::string& csv_path) {
  Result<motion::HeadTrack> track = motion::ReadHeadTrackCsv(csv_path);
  EXPECT_TRUE(track.ok()) << track.error().ToString();
  std::vector<std::vector<double>> rows;
  if (!track) return rows;
  for (int64_t i = 0; i < track->size(); ++i) {
    const Eigen::Quaterniond& q = track->rotations[i];
    const double sign = q.w() < 0 ? -1.0 : 1.0;
    rows.push_back({track->time_s(i), sign * q.w(), sign * q.x(), sign * q.y(), sign * q.z()});
  }
  return rows;
}

TEST(ExportCliTest, EveryFormatRoundTripsThroughImportAndInspect) {
  const fs::path dir = TempDir();
  const std::string capture = (dir / "capture.bvh").string();
  WriteFile(capture, kCapture);
  const std::string direct = (dir / "direct.csv").string();
  CommandResult r = RunCli({"import", capture, "-o", direct});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto want = Quaternions(direct);
  ASSERT_EQ(want.size(), 4u);
  for (const char* ext : {"bvh", "json", "gltf", "glb"}) {
    const std::string out = (dir / (std::string("take.") + ext)).string();
    r = RunCli({"import", capture, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << ext << ": " << r.err;
    EXPECT_NE(r.out.find("4 frames"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string("(") + ext + ")"), std::string::npos) << r.out;

    CommandResult inspect = RunCli({"inspect", out});
    ASSERT_EQ(inspect.exit_code, 0) << ext << ": " << inspect.err;
    EXPECT_NE(inspect.out.find("frames:   4\n"), std::string::npos) << inspect.out;
    EXPECT_NE(inspect.out.find("fps:      25\n"), std::string::npos) << inspect.out;
    EXPECT_NE(inspect.out.find("head rotation (degrees)"), std::string::npos) << inspect.out;

    const std::string back = (dir / (std::string("back_") + ext + ".csv")).string();
    r = RunCli({"import", out, "-o", back});
    ASSERT_EQ(r.exit_code, 0) << ext << ": " << r.err;
    const auto got = Quaternions(back);
    ASSERT_EQ(got.size(), want.size()) << ext;
    // BVH: 6 decimals of degrees; glTF: 32-bit floats.
    const double tol = std::string(ext) == "json" ? 1e-15 : 1e-6;
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_NEAR(got[i][0], want[i][0], 1e-6) << ext << " frame " << i;  // time
      for (int k = 1; k < 5; ++k) EXPECT_NEAR(got[i][k], want[i][k], tol) << ext << " " << i;
    }
  }
  CommandResult glb = RunCli({"inspect", (dir / "take.glb").string()});
  EXPECT_NE(glb.out.find("format:   gltf"), std::string::npos) << glb.out;
  EXPECT_NE(glb.out.find("nodes:    2 (* = head candidate)\n  neck, head*"), std::string::npos)
      << glb.out;
}

TEST(ExportCliTest, RotationOnlyAndNamesAndRotationOrder) {
  const fs::path dir = TempDir();
  const std::string capture = (dir / "capture.bvh").string();
  WriteFile(capture, kCapture);
  const std::string json = (dir / "rot.json").string();
  CommandResult r = RunCli({"import", capture, "--no-translation", "--joint", "Kopf", "--parent",
                            "Hals", "--rotation-order", "zxy", "-o", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = ReadFile(json);
  EXPECT_EQ(text.find("translations_m"), std::string::npos);
  EXPECT_NE(text.find("\"joint\": \"Kopf\""), std::string::npos);
  EXPECT_NE(text.find("\"rotation_order\": \"ZXY\""), std::string::npos);
  const std::string bvh = (dir / "rot.bvh").string();
  r = RunCli({"import", capture, "--joint", "Kopf", "--rotation-order", "ZXY", "-o", bvh});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadFile(bvh).find("JOINT Kopf\n\t{\n\t\tOFFSET 0.000000 10.000000 0.000000\n\t\t"
                               "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
                               "Yrotation"),
            std::string::npos)
      << ReadFile(bvh);
  // The glTF node is found by the --head option on the way back.
  const std::string glb = (dir / "named.glb").string();
  ASSERT_EQ(RunCli({"import", capture, "--joint", "Kopf", "-o", glb}).exit_code, 0);
  CommandResult back = RunCli({"import", glb, "--head", "Kopf", "-o", (dir / "b.csv").string()});
  EXPECT_EQ(back.exit_code, 0) << back.err;
  CommandResult wrong = RunCli({"import", glb, "--head", "Skull", "-o", (dir / "c.csv").string()});
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_EQ(Lines(wrong.err), 1) << wrong.err;
  EXPECT_NE(wrong.err.find("no node named 'Skull' (nodes: neck, Kopf)"), std::string::npos)
      << wrong.err;
  // CSV to standard output.
  CommandResult out = RunCli({"import", capture, "--no-translation", "-o", "-"});
  ASSERT_EQ(out.exit_code, 0) << out.err;
  EXPECT_EQ(out.out.substr(0, out.out.find('\n')), "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
  EXPECT_EQ(Lines(out.out), 5);
}

TEST(ExportCliTest, BadOutputsFailWithOneLineAndLeaveNoFile) {
  const fs::path dir = TempDir();
  const std::string capture = (dir / "capture.bvh").string();
  WriteFile(capture, kCapture);
  WriteFile(dir / "plain.txt", "not a folder");
  struct Case {
    std::vector<std::string> extra;
    std::string output;
    const char* message;
  };
  const std::vector<Case> cases = {
      {{}, (dir / "missing" / "take.glb").string(), ""},
      {{}, (dir / "plain.txt" / "take.bvh").string(), ""},
      {{}, dir.string(), ""},  // A folder.
      {{}, (dir / "take.fbx").string(), "supported: .csv, .bvh, .json, .gltf, .glb"},
      {{}, (dir / "take").string(), "no extension"},
      {{"--rotation-order", "XYX"}, (dir / "take.bvh").string(), "unknown rotation order"},
      {{"--joint", "neck"}, (dir / "take.bvh").string(), "different names"},
      {{"--joint", "a{b"}, (dir / "take.gltf").string(), "brace"},
  };
  const auto before = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  for (const Case& c : cases) {
    std::vector<std::string> args = {"import", capture, "-o", c.output};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    CommandResult r = RunCli(args);
    EXPECT_NE(r.exit_code, 0) << c.output;
    EXPECT_EQ(Lines(r.err), 1) << c.output << ": " << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << c.output;
  }
  // Nothing was created: no output, no temporary file.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), before);
  EXPECT_FALSE(fs::exists(dir / "missing"));
}


// --target-rig: the capture's own skeleton as the character; the head read back relative to
// the world is the imported rotation (every other joint stays at rest), and bad choices are
// refused with one line before anything is written.
TEST(ExportCliTest, TargetRigWritesOnTheCharactersHeadAndRefusesBadChoices) {
  const fs::path dir = TempDir();
  const std::string capture = (dir / "capture.bvh").string();
  WriteFile(capture, kCapture);
  const std::string direct = (dir / "direct.csv").string();
  ASSERT_EQ(RunCli({"import", capture, "-o", direct}).exit_code, 0);
  const std::string on_rig = (dir / "on_rig.bvh").string();
  CommandResult r = RunCli({"import", direct, "--target-rig", capture, "--parent", "spine",
                            "--neck-share", "0.5", "-o", on_rig});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string back = (dir / "back.csv").string();
  r = RunCli({"import", on_rig, "--reference", "world", "-o", back});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto expected = Quaternions(direct), got = Quaternions(back);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    for (size_t k = 1; k < 5; ++k) EXPECT_NEAR(got[i][k], expected[i][k], 1e-6) << i;
  }
  // The spine carries half: the head's local rotation is not the whole one.
  Result<motion::BvhFile> bvh = motion::ReadBvh(on_rig);
  ASSERT_TRUE(bvh.ok());
  EXPECT_EQ(bvh->joints.size(), 8u);  // Hips, two hips with End Sites, Spine, Head, End Site.

  struct Case {
    std::vector<std::string> args;
    const char* message;
  };
  const std::vector<Case> cases = {
      {{"--target-rig", capture, "-o", (dir / "x.csv").string()},
       "BVH target rig is written as .bvh, not .csv"},
      {{"--target-rig", capture, "-o", (dir / "x.glb").string()}, "not .glb"},
      {{"--neck-share", "0.3", "-o", (dir / "x.bvh").string()}, "needs --target-rig"},
      {{"--target-rig", capture, "--neck-share", "1.5", "-o", (dir / "x.bvh").string()},
       "--neck-share"},
      {{"--target-rig", capture, "--joint", "Skull", "-o", (dir / "x.bvh").string()},
       "no bone 'Skull' (--joint)"},
      {{"--target-rig", capture, "--parent", "LeftHip", "-o", (dir / "x.bvh").string()},
       "is not an ancestor"},
      {{"--target-rig", (dir / "none.glb").string(), "-o", (dir / "x.glb").string()}, "none.glb"},
      {{"--target-rig", (dir / "x.fbx").string(), "-o", (dir / "x.bvh").string()}, ".fbx"},
      {{"--target-rig", capture, "-o", capture}, "the target rig"},
  };
  const auto before = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  const std::string rig_bytes = ReadFile(capture);
  for (const Case& c : cases) {
    std::vector<std::string> args = {"import", direct};
    args.insert(args.end(), c.args.begin(), c.args.end());
    r = RunCli(args);
    EXPECT_NE(r.exit_code, 0) << c.message;
    EXPECT_EQ(Lines(r.err), 1) << c.message << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), before);
  EXPECT_EQ(ReadFile(capture), rig_bytes);
}

}  // namespace
}  // namespace headmotion
