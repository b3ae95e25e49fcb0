// `headmotion import / inspect VIDEO` and `db build --videos` with the real face tracker
// (ffmpeg, node, headless Chromium, MediaPipe Face Mesh) on a few seconds of a StyleTalk clip,
// checked against the clip's 3DMM coefficients; and the bad inputs: no face, no sound, a
// truncated file, Chromium or the npm package missing. Skips (like the viewer's test) without
// Chromium, node, ffmpeg, the npm packages or the shared data.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/import.h"
#include "support/ffprobe.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::HaveShared;
using testing::kDegreesPerRadian;
using testing::ReadFile;
using testing::RunCli;
using testing::SharedPath;
using testing::TempDir;

const std::string kFacemeshDir = HEADMOTION_FACEMESH_DIR;
constexpr int kClipStart = 60;  // Video frame; the .mat row of video frame f is f - 2.
constexpr int kClipFrames = 120;

std::string Chromium() {
  const char* env = std::getenv("CHROMIUM");
  return env && *env ? env : "/usr/bin/chromium";
}

// Why the tracker cannot run here, or empty.
std::string MissingPrerequisite() {
  if (!HaveShared()) return "no shared data";
  if (!testing::HaveFfmpeg()) return "no ffmpeg";
  if (std::system("node --version >/dev/null 2>&1") != 0) return "no node (apt-get install nodejs)";
  if (!fs::exists(Chromium())) return Chromium() + " not found (apt-get install chromium)";
  if (!fs::exists(fs::path(kFacemeshDir) / "node_modules/@mediapipe/face_mesh/package.json")) {
    return "facemesh/node_modules/@mediapipe/face_mesh missing (make facemesh-deps)";
  }
  return "";
}

#define SKIP_WITHOUT_TRACKER()                         \
  do {                                                 \
    const std::string missing = MissingPrerequisite(); \
    if (!missing.empty()) GTEST_SKIP() << missing;     \
  } while (false)

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

void Ffmpeg(const std::string& args) {
  const std::string command = "ffmpeg -nostdin -v error -y " + args;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

// Frames [kClipStart, kClipStart + kClipFrames) of Obama_clip1, re-encoded (index first, so
// that a cut-off file still decodes up to the cut); with `sound`, the speech of those frames.
fs::path Clip(const fs::path& dir, const std::string& name, bool sound) {
  const fs::path out = dir / name;
  const std::string video = SharedPath("corpus/styletalk/video/Obama_clip1.mp4");
  const std::string wav = SharedPath("corpus/styletalk/Obama_clip1.wav");
  const std::string trim = "-vf trim=start_frame=" + std::to_string(kClipStart) +
                           ":end_frame=" + std::to_string(kClipStart + kClipFrames) +
                           ",setpts=PTS-STARTPTS -c:v libx264 -preset ultrafast -crf 16 "
                           "-pix_fmt yuv420p -movflags +faststart ";
  // The .mat (and its audio) start at video frame 2.
  const double audio_start = (kClipStart - 2) / 30.0;
  if (sound) {
    Ffmpeg("-i '" + video + "' -ss " + std::to_string(audio_start) + " -t " +
           std::to_string(kClipFrames / 30.0) + " -i '" + wav + "' -map 0:v -map 1:a " + trim +
           "-c:a aac '" + out.string() + "'");
  } else {
    Ffmpeg("-i '" + video + "' " + trim + "'" + out.string() + "'");
  }
  return out;
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(VideoCliTest, ImportFollowsThe3dmmOnEveryAxisWithItsSign) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = Clip(dir, "clip.mp4", false);
  const fs::path out = dir / "clip.csv";
  CommandResult r = RunCli({"import", clip.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("of video head motion"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("face in 120 of 120 frames"), std::string::npos) << r.err;
  Result<motion::HeadTrack> video = motion::ReadHeadTrackCsv(out.string());
  ASSERT_TRUE(video) << video.error().ToString();
  ASSERT_EQ(video->size(), kClipFrames);
  EXPECT_DOUBLE_EQ(video->fps, 30.0);
  motion::ImportOptions options;
  options.fps = 30;
  Result<motion::HeadTrack> mat =
      motion::Import3dmmMat(SharedPath("corpus/styletalk/Obama_clip1.mat"), options);
  ASSERT_TRUE(mat) << mat.error().ToString();
  std::vector<double> ours[3], theirs[3];
  for (int64_t i = 0; i < video->size(); ++i) {
    ASSERT_TRUE(video->is_valid(i));
    const motion::YawPitchRoll a = motion::ToYawPitchRoll(video->rotations[i]);
    const motion::YawPitchRoll b = motion::ToYawPitchRoll(mat->rotations[i + kClipStart - 2]);
    ours[0].push_back(a.yaw), ours[1].push_back(a.pitch), ours[2].push_back(a.roll);
    theirs[0].push_back(b.yaw), theirs[1].push_back(b.pitch), theirs[2].push_back(b.roll);
  }
  const char* axis[] = {"yaw", "pitch", "roll"};
  for (int k = 0; k < 3; ++k) {
    // A sign error would give a strongly negative correlation.
    EXPECT_GT(Correlation(ours[k], theirs[k]), 0.8) << axis[k];
  }
}

// A phone's upright video is stored as landscape frames with a display rotation: the head is
// imported as displayed, and a frame that is not square keeps its displayed width and height.
TEST(VideoCliTest, DisplayRotationIsAppliedBeforeTheFaceIsTracked) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = Clip(dir, "clip.mp4", false);
  const fs::path upright = dir / "upright.mp4";
  const fs::path stored = dir / "stored.mp4";
  const fs::path tagged = dir / "tagged.mp4";
  const std::string encode = " -c:v libx264 -preset ultrafast -crf 16 -pix_fmt yuv420p ";
  Ffmpeg("-i '" + clip.string() + "' -vf pad=320:256:32:0" + encode + "'" + upright.string() + "'");
  // Stored turned a quarter clockwise, shown turned back by the display matrix.
  Ffmpeg("-i '" + upright.string() + "' -vf transpose=1" + encode + "'" + stored.string() + "'");
  Ffmpeg("-i '" + stored.string() + "' -c copy -metadata:s:v rotate=90 '" + tagged.string() + "'");
  const fs::path a = dir / "upright.csv", b = dir / "tagged.csv";
  CommandResult r = RunCli({"import", upright.string(), "-o", a.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli({"import", tagged.string(), "-o", b.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("display rotation 90 degrees"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("face in 120 of 120 frames"), std::string::npos) << r.err;
  Result<motion::HeadTrack> ta = motion::ReadHeadTrackCsv(a.string());
  Result<motion::HeadTrack> tb = motion::ReadHeadTrackCsv(b.string());
  ASSERT_TRUE(ta && tb);
  ASSERT_EQ(ta->size(), tb->size());
  double worst = 0.0;
  for (int64_t i = 0; i < ta->size(); ++i) {
    worst = std::max(worst, ta->rotations[i].angularDistance(tb->rotations[i]) * 180.0 / M_PI);
  }
  EXPECT_LT(worst, 2.0);  // The same head; only the second encoding differs.
}

TEST(VideoCliTest, InspectNamesTheStreamsAndTheFaces) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = Clip(dir, "clip.mp4", true);
  CommandResult r = RunCli({"inspect", clip.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["format"], "video");
  EXPECT_EQ(doc["frames"], kClipFrames);
  EXPECT_DOUBLE_EQ(doc["fps"].get<double>(), 30.0);
  EXPECT_EQ(doc["gap_frames"], 0);
  EXPECT_GT(doc["head_rotation_deg"]["pitch"]["std"].get<double>(), 1.0);
  const std::string notes = doc["notes"].dump();
  EXPECT_NE(notes.find("face in 120 of 120 frames"), std::string::npos) << notes;
  EXPECT_EQ(notes.find("several faces"), std::string::npos) << notes;
  EXPECT_NE(doc["items"].dump().find("audio"), std::string::npos);
}

TEST(VideoCliTest, NoFaceIsOneLineCountingTheFrames) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = dir / "pattern.mp4";
  Ffmpeg("-f lavfi -i testsrc=size=160x120:rate=25:duration=1 -c:v libx264 -preset ultrafast '" +
         clip.string() + "'");
  const fs::path out = dir / "pattern.csv";
  CommandResult r = RunCli({"import", clip.string(), "-o", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(clip.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no face found in 25 frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(VideoCliTest, TruncatedVideoImportsTheFramesBeforeTheDamage) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = Clip(dir, "clip.mp4", false);
  fs::resize_file(clip, fs::file_size(clip) * 6 / 10);
  const fs::path out = dir / "clip.csv";
  CommandResult r = RunCli({"import", clip.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("damaged video"), std::string::npos) << r.err;
  Result<motion::HeadTrack> track = motion::ReadHeadTrackCsv(out.string());
  ASSERT_TRUE(track) << track.error().ToString();
  EXPECT_GT(track->size(), kClipFrames / 3);
  EXPECT_LT(track->size(), kClipFrames);
}

TEST(VideoCliTest, MissingChromiumOrPackageIsOneLineNamingWhatToInstall) {
  SKIP_WITHOUT_TRACKER();
  const fs::path dir = TempDir();
  const fs::path clip = dir / "short.mp4";
  Ffmpeg("-f lavfi -i testsrc=size=64x48:rate=10:duration=0.3 -c:v libx264 -preset ultrafast '" +
         clip.string() + "'");
  const fs::path out = dir / "short.csv";
  setenv("CHROMIUM", "/nonexistent/chromium", 1);
  CommandResult r = RunCli({"import", clip.string(), "-o", out.string()});
  unsetenv("CHROMIUM");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("apt-get install chromium"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  // A tracker folder without its npm packages.
  const fs::path bare = dir / "facemesh";
  fs::create_directories(bare);
  fs::copy_file(fs::path(kFacemeshDir) / "track.mjs", bare / "track.mjs");
  setenv("HEADMOTION_FACEMESH_DIR", bare.c_str(), 1);
  r = RunCli({"import", clip.string(), "-o", out.string()});
  unsetenv("HEADMOTION_FACEMESH_DIR");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("npm package @mediapipe/face_mesh missing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(VideoCliTest, DbBuildFromVideosLeavesOutTheSilentAndTheFaceless) {
  SKIP_WITHOUT_TRACKER();
  const fs::path root = TempDir();
  const fs::path dir = root / "speaker";
  fs::create_directories(dir);
  Clip(dir, "talk.mp4", true);
  Clip(dir, "silent.mp4", false);
  Ffmpeg(
      "-f lavfi -i testsrc=size=160x120:rate=25:duration=1 -f lavfi -i "
      "sine=frequency=180:duration=1 -c:v libx264 -preset ultrafast -c:a aac '" +
      (dir / "pattern.mkv").string() + "'");
  testing::WriteFile(dir / "notes.txt", "not a video\n");
  const fs::path db = root / "videos.hmdb";
  CommandResult r = RunCli({"db", "build", "--videos", dir.string(), "-o", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("left out silent: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no audio stream"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left out pattern: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no face found in 25 frames"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("notes"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("built "), std::string::npos) << r.out;
  CommandResult info = RunCli({"db", "info", db.string(), "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("talk"), std::string::npos);

  // Nothing usable: an error, and no database.
  fs::remove(dir / "talk.mp4");
  const fs::path none = root / "none.hmdb";
  r = RunCli({"db", "build", "--videos", dir.string(), "-o", none.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no usable takes"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(none));
}

}  // namespace
}  // namespace headmotion
