// The `headmotion render` and `headmotion plot-motion` contracts, through the built binary, on a
// real take of the shared corpus and on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "support/ffprobe.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::Ffprobe;
using testing::HaveFfmpeg;
using testing::HaveShared;
using testing::ReadFile;
using testing::RunCli;
using testing::SharedPath;
using testing::TempDir;
using testing::WriteFile;

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// The first `frames` frames of a corpus take, imported through the CLI.
std::string TakeExcerpt(const fs::path& dir, const std::string& take, int frames) {
  const fs::path full = dir / (take + ".csv");
  auto r =
      RunCli({"import", SharedPath("corpus/manifest.json"), "--take", take, "-o", full.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(ReadFile(full));
  std::string line, cut;
  for (int i = 0; i <= frames && std::getline(in, line); ++i) cut += line + "\n";
  const fs::path excerpt = dir / (take + "-" + std::to_string(frames) + ".csv");
  WriteFile(excerpt, cut);
  return excerpt.string();
}

uint32_t BigEndian32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<uint8_t>(bytes[at + i]);
  return v;
}

const char* kTinyBvh =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n\tJOINT Head\n\t{\n\t\tOFFSET 0 60 0\n\t\tCHANNELS 3 "
    "Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 20 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.04\n"
    "0 90 0 0 0 0 0 0 0\n0 90 0 0 0 0 0 5 0\n0 90 0 0 0 0 0 10 0\n";

TEST(RenderCliTest, RealTakeWithItsSpeech) {
  if (!HaveShared()) GTEST_SKIP() << "shared corpus not available";
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto dir = TempDir();
  // Three seconds of a monocular-video take at 30 fps, with the take's 10 s recording.
  std::string motion = TakeExcerpt(dir, "styletalk-feifeili-clip1", 90);
  const fs::path out = dir / "take.mp4";
  auto r = RunCli({"render", motion, "--audio", SharedPath("corpus/styletalk/feifeili_clip1.wav"),
                   "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // No progress line when stderr is not a terminal.
  EXPECT_NE(r.out.find("rendered 90 frames (30 fps, 3 s, 640x480, with audio)"), std::string::npos)
      << r.out;
  auto p = Ffprobe(out);
  EXPECT_EQ(p["stream.0.codec_type"], "video");
  EXPECT_EQ(p["stream.0.codec_name"], "h264");
  EXPECT_EQ(p["stream.0.width"], "640");
  EXPECT_EQ(p["stream.0.height"], "480");
  EXPECT_NEAR(std::stoi(p["stream.0.nb_frames"]), 90, 1);
  EXPECT_NEAR(std::stod(p["stream.0.duration"]), 3.0, 1.0 / 30);
  EXPECT_EQ(p["stream.1.codec_type"], "audio");
  EXPECT_EQ(p["stream.1.codec_name"], "aac");
  EXPECT_NEAR(std::stod(p["stream.1.duration"]), 3.0, 1.0 / 30);
  EXPECT_NEAR(std::stod(p["format.duration"]), 3.0, 1.0 / 30);
  // Nothing but the inputs and the video in the folder.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 3);
}

// The main job seen: head motion synthesised for a LibriVox recording on the built-in
// database, rendered with that recording's speech.
TEST(RenderCliTest, SynthesisedSpeechWithItsAudio) {
  if (!fs::exists(HEADMOTION_DEFAULT_DB_FILE)) GTEST_SKIP() << "default database not built";
  if (!fs::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto dir = TempDir();
  const std::string speech = testing::kLibriVoxClip;
  const fs::path bvh = dir / "speech.bvh", out = dir / "speech.mp4";
  auto r = RunCli({"synth", speech, "-o", bvh.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli({"render", bvh.string(), "--audio", speech, "--size", "320x240", "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double audio_s = std::stod(Ffprobe(speech)["format.duration"]);
  auto p = Ffprobe(out);
  EXPECT_EQ(p["stream.0.codec_type"], "video");
  // The synthesised track covers the audio within a frame, and so does the video.
  EXPECT_NEAR(std::stoi(p["stream.0.nb_frames"]), audio_s * 30.0, 1.0);
  EXPECT_NEAR(std::stod(p["stream.0.duration"]), audio_s, 1.0 / 30);
  EXPECT_EQ(p["stream.1.codec_type"], "audio");
  EXPECT_NEAR(std::stod(p["stream.1.duration"]), audio_s, 1.0 / 30);
  // The head moves: frames a second apart differ.
  std::vector<std::string> frames;
  for (const char* t : {"1.0", "2.0"}) {
    const fs::path png = dir / (std::string("at-") + t + ".png");
    r = RunCli({"render", bvh.string(), "--time", t, "--size", "320x240", "-o", png.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    frames.push_back(ReadFile(png));
  }
  EXPECT_NE(frames[0], frames[1]);
}

TEST(RenderCliTest, TracksSideBySideAtTheFirstTracksRate) {
  if (!HaveShared()) GTEST_SKIP() << "shared corpus not available";
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto dir = TempDir();
  std::string take = TakeExcerpt(dir, "styletalk-feifeili-clip1", 30);  // 1 s at 30 fps.
  WriteFile(dir / "tiny.bvh", kTinyBvh);  // A capture file, read directly: 0.12 s at 25 fps.
  const fs::path out = dir / "side.mp4";
  auto r = RunCli({"render", take, (dir / "tiny.bvh").string(), "--labels", "take,tiny", "--size",
                   "640x240", "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no audio"), std::string::npos) << r.out;
  auto p = Ffprobe(out);
  EXPECT_EQ(p["stream.0.width"], "640");
  EXPECT_EQ(p["stream.0.height"], "240");
  EXPECT_EQ(p["stream.0.nb_frames"], "30");
  EXPECT_EQ(p.count("stream.1.codec_type"), 0u);
  // --fps resamples every track.
  r = RunCli({"render", take, "--fps", "15", "--size", "320x240", "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Ffprobe(out)["stream.0.nb_frames"], "15");
}

TEST(RenderCliTest, StillFrameAsPng) {
  auto dir = TempDir();
  WriteFile(dir / "tiny.bvh", kTinyBvh);
  const fs::path png = dir / "frame.png";
  auto r = RunCli({"render", (dir / "tiny.bvh").string(), "--time", "0.08", "--size", "320x240",
                   "-o", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string bytes = ReadFile(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(BigEndian32(bytes, 16), 320u);
  EXPECT_EQ(BigEndian32(bytes, 20), 240u);
}

TEST(RenderCliTest, BadInputGivesOneLineNonZeroExitAndNoOutput) {
  auto dir = TempDir();
  WriteFile(dir / "tiny.bvh", kTinyBvh);
  WriteFile(dir / "text.wav", "hello");
  WriteFile(dir / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n");
  const std::string bvh = (dir / "tiny.bvh").string();
  fs::create_directories(dir / "dir.mp4");
  struct Case {
    std::string name;
    std::vector<std::string> args;
    std::string output, reason;
  };
  auto out = [&](const std::string& name) { return (dir / name).string(); };
  std::vector<Case> cases = {
      {"missing motion", {(dir / "missing.csv").string()}, out("a.mp4"), "missing.csv"},
      {"broken motion", {(dir / "broken.bvh").string()}, out("b.mp4"), "broken.bvh"},
      {"bad audio", {bvh, "--audio", (dir / "text.wav").string()}, out("c.mp4"), "text.wav"},
      {"missing audio", {bvh, "--audio", (dir / "none.wav").string()}, out("d.mp4"), "none.wav"},
      {"unwritable", {bvh}, (dir / "no" / "e.mp4").string(), "does not exist"},
      {"directory", {bvh}, out("dir.mp4"), "is a directory"},
      {"extension", {bvh}, out("f.avi"), "must end in .mp4"},
      {"labels", {bvh, bvh, "--labels", "one"}, out("g.mp4"), "1 labels for 2 motion files"},
      {"odd size", {bvh, "--size", "641x480"}, out("h.mp4"), "even"},
      {"bad size", {bvh, "--size", "big"}, out("i.mp4"), "WIDTHxHEIGHT"},
      {"no ffmpeg", {bvh, "--ffmpeg", "no-such-encoder"}, out("j.mp4"), "not found on PATH"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"render"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"-o", c.output});
    auto r = RunCli(args);
    EXPECT_NE(r.exit_code, 0) << c.name;
    EXPECT_EQ(Lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << c.name << ": " << r.err;
    if (c.name != "directory") {
      EXPECT_FALSE(fs::exists(c.output)) << c.name;
    }
  }
  // Only the inputs are left (no temporary files).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 3);
  EXPECT_NE(RunCli({"render", bvh}).exit_code, 0);  // -o is required.
}

TEST(PlotMotionCliTest, PngAndSvgOfTheRequestedSize) {
  if (!HaveShared()) GTEST_SKIP() << "shared corpus not available";
  auto dir = TempDir();
  std::string take = TakeExcerpt(dir, "styletalk-feifeili-clip1", 300);
  const fs::path png = dir / "motion.png", svg = dir / "motion.svg";
  auto r =
      RunCli({"plot-motion", take, "--audio", SharedPath("corpus/styletalk/feifeili_clip1.wav"),
              "-o", png.string(), "--width", "1200", "--height", "900"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  std::string bytes = ReadFile(png);
  ASSERT_GT(bytes.size(), 10000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(BigEndian32(bytes, 16), 1200u);
  EXPECT_EQ(BigEndian32(bytes, 20), 900u);
  r = RunCli({"plot-motion", take, "-o", svg.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string text = ReadFile(svg);
  EXPECT_EQ(text.rfind("<?xml", 0), 0u);
  // 10 s: 40 px per second plus margins, one panel (no translation in this take).
  EXPECT_NE(text.find("width=\"900pt\" height=\"376pt\""), std::string::npos);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
}

TEST(PlotMotionCliTest, BadInputGivesOneLineNonZeroExitAndNoOutput) {
  auto dir = TempDir();
  WriteFile(dir / "tiny.bvh", kTinyBvh);
  WriteFile(dir / "text.wav", "hello");
  const std::string bvh = (dir / "tiny.bvh").string();
  struct Case {
    std::string name;
    std::vector<std::string> args;
    std::string output, reason;
  };
  std::vector<Case> cases = {
      {"missing motion", {(dir / "none.bvh").string()}, (dir / "a.png").string(), "none.bvh"},
      {"bad audio",
       {bvh, "--audio", (dir / "text.wav").string()},
       (dir / "b.png").string(),
       "text.wav"},
      {"extension", {bvh}, (dir / "c.pdf").string(), "must end in .png or .svg"},
      {"unwritable", {bvh}, (dir / "no" / "d.png").string(), "does not exist"},
      {"too small", {bvh, "--width", "50"}, (dir / "e.png").string(), "200 - 20000"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"plot-motion"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"-o", c.output});
    auto r = RunCli(args);
    EXPECT_NE(r.exit_code, 0) << c.name;
    EXPECT_EQ(Lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(c.output)) << c.name;
  }
}

}  // namespace
}  // namespace headmotion
