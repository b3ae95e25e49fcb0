// The MP4 writer: the encoder contract through the real ffmpeg (checked with ffprobe), and every
// way the encoder can fail through stand-in programs: no output file, no temporary left, no
// child left behind, no hang.
#include "headmotion/render/video.h"

#include <gtest/gtest.h>
#include <sndfile.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <filesystem>

#include "support/ffprobe.h"
#include "support/lsan_fontconfig.h"
#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion::render {
namespace {

namespace fs = std::filesystem;
using testing::Ffprobe;
using testing::HaveFfmpeg;
using testing::TempDir;

motion::HeadTrack Nodding(double fps, int frames) {
  motion::HeadTrack t;
  t.fps = fps;
  t.info.source_file = "nod.csv";
  for (int i = 0; i < frames; ++i) {
    t.rotations.push_back(motion::FromYawPitchRoll({0, 0.3 * std::sin(i * 0.2), 0}));
  }
  return t;
}

std::string Voice(const fs::path& dir, double seconds) {
  std::string path = (dir / ("voice" + std::to_string(seconds) + ".wav")).string();
  auto x = testing::SynthVoice(16000, seconds, [](double t) { return 120.0 + 20 * t; });
  EXPECT_TRUE(testing::WriteAudio(path, x, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  return path;
}

int FilesIn(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

using headmotion::testing::NoChildProcesses;

// A stand-in for ffmpeg: a shell script.
std::string Script(const fs::path& dir, const std::string& name, const std::string& body) {
  fs::path path = dir / name;
  testing::WriteFile(path, "#!/bin/sh\n" + body + "\n");
  fs::permissions(path, fs::perms::owner_all);
  return path.string();
}

TEST(VideoTest, EncodesEveryFrameAtTheTracksRate) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto dir = TempDir();
  auto out = dir / "nod.mp4";
  VideoOptions options;
  options.width = 320;
  options.height = 240;
  Result<VideoReport> report = WriteVideo({Nodding(25, 50)}, out.string(), options);
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(report->frames, 50);
  EXPECT_FALSE(report->has_audio);
  auto p = Ffprobe(out);
  EXPECT_EQ(p["stream.0.codec_name"], "h264");
  EXPECT_EQ(p["stream.0.pix_fmt"], "yuv420p");
  EXPECT_EQ(p["stream.0.width"], "320");
  EXPECT_EQ(p["stream.0.height"], "240");
  EXPECT_EQ(p["stream.0.nb_frames"], "50");
  EXPECT_NEAR(std::stod(p["format.duration"]), 2.0, 1.0 / 25);
  EXPECT_EQ(p.count("stream.1.codec_type"), 0u);  // Video only.
  EXPECT_EQ(FilesIn(dir), 1);
  EXPECT_TRUE(NoChildProcesses());
}

TEST(VideoTest, AudioIsCutOrPaddedToTheMotion) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  auto dir = TempDir();
  for (double audio_s : {0.8, 3.0}) {
    auto out = dir / ("with_audio" + std::to_string(audio_s) + ".mp4");
    VideoOptions options;
    options.width = 160;
    options.height = 120;
    options.audio_path = Voice(dir, audio_s);
    Result<VideoReport> report = WriteVideo({Nodding(30, 45)}, out.string(), options);
    ASSERT_TRUE(report.ok()) << report.error().ToString();
    EXPECT_TRUE(report->has_audio);
    auto p = Ffprobe(out);
    EXPECT_EQ(p["stream.0.nb_frames"], "45") << audio_s;
    EXPECT_EQ(p["stream.1.codec_type"], "audio") << audio_s;
    EXPECT_EQ(p["stream.1.codec_name"], "aac") << audio_s;
    EXPECT_NEAR(std::stod(p["stream.1.duration"]), 1.5, 1.0 / 30) << audio_s;
    EXPECT_NEAR(std::stod(p["format.duration"]), 1.5, 1.0 / 30) << audio_s;
  }
  EXPECT_TRUE(NoChildProcesses());
}

TEST(VideoTest, SendsEveryFrameAndRenamesTheOutputIntoPlace) {
  auto dir = TempDir();
  // Counts its input bytes into the output file (its last argument).
  std::string fake = Script(dir, "count", "for a; do out=$a; done; wc -c > \"$out\"");
  auto out = dir / "counted.mp4";
  VideoOptions options;
  options.ffmpeg = fake;
  options.width = 64;
  options.height = 48;
  Result<VideoReport> report = WriteVideo({Nodding(10, 7)}, out.string(), options);
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(std::stoll(testing::ReadFile(out)), 7LL * 64 * 48 * 3);
  EXPECT_EQ(FilesIn(dir), 2);  // The script and the output.
  EXPECT_TRUE(NoChildProcesses());
}

TEST(VideoTest, EncoderFailuresLeaveNothingBehind) {
  auto dir = TempDir();
  struct Case {
    std::string name, body, reason;
    double timeout_s = 120;
  };
  const std::vector<Case> cases = {
      {"exits at once", "echo 'Unknown encoder libx264' >&2; exit 1", "Unknown encoder libx264"},
      {"dies mid-stream", "head -c 100000 > /dev/null; echo 'broken' >&2; exit 3",
       "ffmpeg stopped at frame"},
      {"killed", "head -c 50000 > /dev/null; kill -9 $$", "ffmpeg stopped at frame"},
      {"fails at the end", "cat > /dev/null; echo 'Conversion failed!' >&2; exit 1",
       "Conversion failed!"},
      {"writes nothing", "cat > /dev/null; exit 0", "ffmpeg wrote no output"},
      {"never reads", "sleep 30", "stalled", 0.5},
      {"never exits", "cat > /dev/null; sleep 30", "did not finish", 0.5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    VideoOptions options;
    options.ffmpeg = Script(dir, "fake", c.body);
    options.width = 320;
    options.height = 240;
    options.stall_timeout_s = c.timeout_s;
    auto out = dir / "out.mp4";
    Result<VideoReport> report = WriteVideo({Nodding(30, 60)}, out.string(), options);
    ASSERT_FALSE(report.ok());
    EXPECT_EQ(report.error().file, out.string());
    EXPECT_NE(report.error().ToString().find(c.reason), std::string::npos)
        << report.error().ToString();
    EXPECT_EQ(report.error().ToString().find('\n'), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(FilesIn(dir), 1);  // The script only: no temporary left.
    EXPECT_TRUE(NoChildProcesses());
  }
}

TEST(VideoTest, RejectsBadArgumentsBeforeStartingTheEncoder) {
  auto dir = TempDir();
  testing::WriteFile(dir / "text.wav", "not audio at all");
  auto out = (dir / "x.mp4").string();
  auto fails = [&](VideoOptions options, const std::string& path, const std::string& reason) {
    Result<VideoReport> r = WriteVideo({Nodding(30, 10)}, path, options);
    EXPECT_FALSE(r.ok()) << reason;
    if (!r.ok()) {
      EXPECT_NE(r.error().ToString().find(reason), std::string::npos) << r.error().ToString();
    }
  };
  VideoOptions odd;
  odd.width = 641;
  odd.height = 480;
  fails(odd, out, "even");
  VideoOptions labels;
  labels.labels = {"a", "b"};
  fails(labels, out, "2 labels given for 1 motion files");
  VideoOptions missing_program;
  missing_program.ffmpeg = "no-such-ffmpeg-program";
  fails(missing_program, out, "'no-such-ffmpeg-program' not found on PATH");
  VideoOptions missing_path;
  missing_path.ffmpeg = (dir / "nothing" / "ffmpeg").string();
  fails(missing_path, out, "not found or not executable");
  VideoOptions bad_audio;
  bad_audio.audio_path = (dir / "text.wav").string();
  fails(bad_audio, out, "text.wav");
  VideoOptions no_audio;
  no_audio.audio_path = (dir / "missing.wav").string();
  fails(no_audio, out, "missing.wav");
  fails({}, (dir / "no" / "dir" / "x.mp4").string(), "does not exist");
  fails({}, (dir / "x.avi").string(), "must end in .mp4");
  fs::create_directories(dir / "d.mp4");
  fails({}, (dir / "d.mp4").string(), "is a directory");
  VideoOptions crf;
  crf.crf = 60;
  fails(crf, out, "crf");
  VideoOptions preset;
  preset.preset = "fast; rm";
  fails(preset, out, "preset");
  EXPECT_FALSE(WriteVideo({}, out, {}).ok());
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(NoChildProcesses());
}

TEST(VideoTest, StillIsTheFrameNearestToTheTime) {
  VideoOptions options;
  options.width = 160;
  options.height = 120;
  motion::HeadTrack track = Nodding(10, 20);
  auto first = RenderStill({track}, -5.0, options);
  auto zero = RenderStill({track}, 0.0, options);
  auto later = RenderStill({track}, 1.04, options);
  auto frame10 = RenderStill({track}, 1.0, options);
  ASSERT_TRUE(first.ok() && zero.ok() && later.ok() && frame10.ok());
  EXPECT_EQ(first->rgb, zero->rgb);
  EXPECT_EQ(later->rgb, frame10->rgb);
  EXPECT_NE(zero->rgb, frame10->rgb);
  EXPECT_EQ(zero->width, 160);
  EXPECT_FALSE(RenderStill({track}, std::nan(""), options).ok());
}

}  // namespace
}  // namespace headmotion::render
