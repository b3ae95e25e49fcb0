// The video importer's two browser-free halves (formats/video/video.h): the landmark stream
// parser, and the fit from landmarks to a head track, on a synthetic face turned by known
// angles. The real face tracker runs in tests/cli/video_cli_test.cc.
#include "headmotion/motion/formats/video/video.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::kDegreesPerRadian;

constexpr int kWidth = 320;
constexpr int kHeight = 240;

// A rigid synthetic face in the canonical head frame (+X the subject's left, +Y up, +Z toward
// the camera), in units of about 8 cm: symmetric pairs mirrored across x = 0, the midline at
// x = 0, forehead top straight above the chin. Landmarks the fit does not use are spread over
// the face so that its extent looks like a face's.
std::vector<Eigen::Vector3d> SyntheticFace() {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> face(kFaceMeshLandmarks);
  for (auto& p : face) p = Eigen::Vector3d(0.8 * u(random), 1.1 * u(random), 0.3 * u(random));
  const int pairs[][2] = {{33, 263},  {133, 362}, {127, 356}, {162, 389}, {21, 251}, {54, 284},
                          {103, 332}, {67, 297},  {109, 338}, {71, 301},  {139, 368}};
  for (const auto& pair : pairs) {
    Eigen::Vector3d left(0.2 + 0.6 * std::abs(u(random)), 0.8 * u(random), 0.2 * u(random));
    face[pair[1]] = left;
    face[pair[0]] = Eigen::Vector3d(-left.x(), left.y(), left.z());
  }
  const int midline[] = {8, 168, 6, 197, 195};
  for (int i : midline) face[i] = Eigen::Vector3d(0.0, 0.8 * u(random), 0.3 + 0.2 * u(random));
  face[10] = Eigen::Vector3d(0.0, 1.0, 0.1);
  face[152] = Eigen::Vector3d(0.0, -1.2, 0.1);
  return face;
}

// The face posed by `angles`, `size` pixels per unit, centred at (cx, cy) pixels, as Face Mesh
// reports it: x, y normalised by width and height with y down, z in units of width, smaller
// toward the camera.
FaceLandmarks Pose(const std::vector<Eigen::Vector3d>& face, const YawPitchRoll& angles, double cx,
                   double cy, double size, std::mt19937* noise = nullptr, double sigma = 0.0) {
  const Eigen::Matrix3d r = FromYawPitchRoll(angles).toRotationMatrix();
  std::normal_distribution<double> n(0.0, sigma);
  FaceLandmarks out;
  for (int k = 0; k < kFaceMeshLandmarks; ++k) {
    Eigen::Vector3d p = size * (r * face[k]);
    if (noise) p += Eigen::Vector3d(n(*noise), n(*noise), n(*noise));
    out[3 * k] = static_cast<float>((cx + p.x()) / kWidth);
    out[3 * k + 1] = static_cast<float>((cy - p.y()) / kHeight);
    out[3 * k + 2] = static_cast<float>(-p.z() / kWidth);
  }
  return out;
}

VideoFitOptions Options() {
  VideoFitOptions options;
  options.image_width = kWidth;
  options.image_height = kHeight;
  return options;
}

std::vector<double> Times(size_t n, double fps) {
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) / fps;
  return t;
}

YawPitchRoll Degrees(double yaw, double pitch, double roll) {
  return {yaw / kDegreesPerRadian, pitch / kDegreesPerRadian, roll / kDegreesPerRadian};
}

// A clip turning on all three axes (different rates), with landmark noise of ~1 pixel.
std::vector<LandmarkFrame> TurningClip(const std::vector<Eigen::Vector3d>& face,
                                       std::vector<YawPitchRoll>& truth) {
  std::mt19937 noise(3);
  std::vector<LandmarkFrame> frames(90);
  for (size_t i = 0; i < frames.size(); ++i) {
    const double t = static_cast<double>(i) / 30.0;
    truth.push_back(
        Degrees(25 * std::sin(2.1 * t), 15 * std::sin(3.3 * t + 1), 12 * std::sin(1.7 * t)));
    frames[i].faces.push_back(
        Pose(face, truth.back(), 160 + 10 * std::sin(t), 120, 50, &noise, 0.7));
  }
  return frames;
}

TEST(VideoFitTest, TurningFaceRecoversEveryAxisWithItsSign) {
  const auto face = SyntheticFace();
  std::vector<YawPitchRoll> truth;
  const auto frames = TurningClip(face, truth);
  VideoFitReport report;
  Result<HeadTrack> track =
      FitLandmarkTrack(frames, Times(frames.size(), 30), 30, Options(), &report);
  ASSERT_TRUE(track) << track.error().ToString();
  ASSERT_EQ(track->size(), 90);
  EXPECT_DOUBLE_EQ(track->fps, 30.0);
  EXPECT_EQ(report.frames_with_face, 90);
  EXPECT_EQ(report.max_faces, 1);
  double worst = 0.0;
  for (int64_t i = 0; i < track->size(); ++i) {
    ASSERT_TRUE(track->is_valid(i)) << i;
    const YawPitchRoll got = ToYawPitchRoll(track->rotations[i]);
    worst = std::max({worst, std::abs(got.yaw - truth[i].yaw), std::abs(got.pitch - truth[i].pitch),
                      std::abs(got.roll - truth[i].roll)});
  }
  EXPECT_LT(worst * kDegreesPerRadian, 1.5);
  EXPECT_GT(report.median_residual_mm, 0.0);
  EXPECT_LT(report.median_residual_mm, 10.0);
}

// A face held still at one pose: the absolute angle and its sign come back on each axis alone.
TEST(VideoFitTest, HeldPoseOnEachAxisHasTheCanonicalSign) {
  const auto face = SyntheticFace();
  const YawPitchRoll poses[] = {Degrees(20, 0, 0),  Degrees(-20, 0, 0), Degrees(0, 15, 0),
                                Degrees(0, -15, 0), Degrees(0, 0, 12),  Degrees(0, 0, -12)};
  for (const YawPitchRoll& pose : poses) {
    std::vector<LandmarkFrame> frames(10);
    for (auto& f : frames) f.faces.push_back(Pose(face, pose, 160, 120, 50));
    Result<HeadTrack> track = FitLandmarkTrack(frames, Times(10, 25), 25, Options(), nullptr);
    ASSERT_TRUE(track) << track.error().ToString();
    const YawPitchRoll got = ToYawPitchRoll(track->rotations[5]);
    EXPECT_NEAR(got.yaw, pose.yaw, 1e-3);
    EXPECT_NEAR(got.pitch, pose.pitch, 1e-3);
    EXPECT_NEAR(got.roll, pose.roll, 1e-3);
  }
}

TEST(VideoFitTest, TranslationFollowsTheImageWithCanonicalSigns) {
  const auto face = SyntheticFace();
  std::vector<LandmarkFrame> frames(3);
  frames[0].faces.push_back(Pose(face, {}, 160, 120, 50));
  frames[1].faces.push_back(Pose(face, {}, 200, 120, 50));  // right in the image: +X
  frames[2].faces.push_back(Pose(face, {}, 160, 80, 60));   // up, and nearer (larger)
  Result<HeadTrack> track = FitLandmarkTrack(frames, Times(3, 30), 30, Options(), nullptr);
  ASSERT_TRUE(track) << track.error().ToString();
  EXPECT_GT(track->translations_m[1].x() - track->translations_m[0].x(), 0.02);
  EXPECT_GT(track->translations_m[2].y() - track->translations_m[0].y(), 0.02);
  EXPECT_GT(track->translations_m[2].z(), track->translations_m[0].z());
}

TEST(VideoFitTest, TracksTheLargestConsistentFaceAmongSeveral) {
  const auto face = SyntheticFace();
  std::vector<LandmarkFrame> frames(20);
  for (size_t i = 0; i < frames.size(); ++i) {
    // A small face in the corner comes first in every frame; the subject is larger.
    frames[i].faces.push_back(Pose(face, Degrees(-30, 0, 0), 50, 50, 15));
    if (i % 5 != 3) frames[i].faces.push_back(Pose(face, Degrees(10, 0, 0), 200, 140, 50));
  }
  VideoFitReport report;
  Result<HeadTrack> track = FitLandmarkTrack(frames, Times(20, 30), 30, Options(), &report);
  ASSERT_TRUE(track) << track.error().ToString();
  EXPECT_EQ(report.max_faces, 2);
  EXPECT_EQ(report.face_tracks, 2);
  EXPECT_EQ(report.frames_with_face, 16);
  for (int64_t i = 0; i < track->size(); ++i) {
    EXPECT_EQ(track->is_valid(i), i % 5 != 3) << i;  // The subject's absence is a gap.
    if (track->is_valid(i)) {
      EXPECT_NEAR(ToYawPitchRoll(track->rotations[i]).yaw * kDegreesPerRadian, 10.0, 0.01);
    }
  }
}

TEST(VideoFitTest, NoFaceIsANotFoundErrorCountingTheFrames) {
  std::vector<LandmarkFrame> frames(12);
  Result<HeadTrack> track = FitLandmarkTrack(frames, Times(12, 30), 30, Options(), nullptr);
  ASSERT_FALSE(track);
  EXPECT_EQ(track.error().code, ErrorCode::kNotFound);
  EXPECT_NE(track.error().message.find("no face found in 12 frames"), std::string::npos);
}

TEST(VideoFitTest, VariableFrameTimesAreResampledToTheRate) {
  const auto face = SyntheticFace();
  // Frames at 0, 1/30, 3/30, 4/30, 6/30, ... (every third missing): yaw grows linearly.
  std::vector<LandmarkFrame> frames;
  std::vector<double> times;
  for (int k = 0; k <= 30; ++k) {
    if (k % 3 == 2) continue;
    times.push_back(k / 30.0);
    frames.emplace_back();
    frames.back().faces.push_back(Pose(face, Degrees(k, 0, 0), 160, 120, 50));
  }
  Result<HeadTrack> track = FitLandmarkTrack(frames, times, 30, Options(), nullptr);
  ASSERT_TRUE(track) << track.error().ToString();
  ASSERT_EQ(track->size(), 31);
  for (int64_t k = 0; k <= 30; ++k) {
    ASSERT_TRUE(track->is_valid(k)) << k;
    EXPECT_NEAR(ToYawPitchRoll(track->rotations[k]).yaw * kDegreesPerRadian, k, 0.01) << k;
  }
}

// The pitch (degrees) of the valid frames of `frames` fitted with or without the axis scales,
// not smoothed.
std::vector<double> UnsmoothedPitches(const std::vector<LandmarkFrame>& frames,
                                      bool fit_axis_scales) {
  VideoFitOptions options = Options();
  options.fit_axis_scales = fit_axis_scales;
  options.smooth = false;
  Result<HeadTrack> track =
      FitLandmarkTrack(frames, Times(frames.size(), 30), 30, options, nullptr);
  EXPECT_TRUE(track) << track.error().ToString();
  std::vector<double> out;
  for (int64_t i = 0; track && i < track->size(); ++i) {
    if (track->is_valid(i))
      out.push_back(ToYawPitchRoll(track->rotations[i]).pitch * kDegreesPerRadian);
  }
  return out;
}

// Face Mesh stretches the stable points with expression; on a face whose upper points lie
// deeper (as the forehead does), a rigid fit turns a vertical stretch into pitch. The fit with
// the shape's scales along the face's axes keeps the pose.
TEST(VideoFitTest, AStretchOfTheFaceDoesNotBecomePitch) {
  auto face = SyntheticFace();
  // Deeper with height, and not in one plane (which would confound pitch with the scales); the
  // forehead top stays level with the chin, so the face's axes are the model's.
  for (int i : StableFaceLandmarks()) {
    if (i != 10) face[i].z() += 0.1 - 0.3 * face[i].y();
  }
  const YawPitchRoll pose = Degrees(10, 5, -4);
  std::vector<LandmarkFrame> frames(60);
  for (size_t f = 0; f < frames.size(); ++f) {
    const double stretch = 1.0 + 0.04 * std::sin(0.5 * static_cast<double>(f));
    auto stretched = face;
    for (auto& p : stretched) p.y() *= stretch;
    frames[f].faces.push_back(Pose(stretched, pose, 160, 120, 50));
  }
  // The pitch's range over the clip.
  auto pitch_range = [&](bool fit_axis_scales) {
    const std::vector<double> pitches = UnsmoothedPitches(frames, fit_axis_scales);
    EXPECT_EQ(pitches.size(), frames.size());  // Every frame valid.
    return pitches.empty() ? 0.0
                           : *std::max_element(pitches.begin(), pitches.end()) -
                                 *std::min_element(pitches.begin(), pitches.end());
  };
  const double rigid = pitch_range(false);
  const double scaled = pitch_range(true);
  EXPECT_GT(rigid, 0.5);    // The stretch does leak into a rigid fit's pitch...
  EXPECT_LT(scaled, 0.02);  // ...and not into the scaled fit's.
}

// Stable points in one tilted plane leave a turn about X and the scales apart not at all: the
// fit keeps the rigid rotation there rather than drifting with the landmarks' noise.
TEST(VideoFitTest, AFlatFaceKeepsTheRigidFit) {
  auto face = SyntheticFace();
  for (int i : StableFaceLandmarks()) face[i].z() = 0.3 - 0.3 * face[i].y();
  const YawPitchRoll pose = Degrees(10, 5, -4);
  std::mt19937 noise(11);
  std::vector<LandmarkFrame> frames(40);
  for (auto& frame : frames) frame.faces.push_back(Pose(face, pose, 160, 120, 50, &noise, 0.7));
  const std::vector<double> rigid = UnsmoothedPitches(frames, false);
  const std::vector<double> scaled = UnsmoothedPitches(frames, true);
  ASSERT_EQ(rigid.size(), scaled.size());
  for (size_t i = 0; i < rigid.size(); ++i) EXPECT_NEAR(scaled[i], rigid[i], 1e-6) << i;
}

TEST(VideoFitTest, RefusesMismatchedTimes) {
  std::vector<LandmarkFrame> frames(3);
  EXPECT_FALSE(FitLandmarkTrack(frames, Times(2, 30), 30, Options(), nullptr));
  EXPECT_FALSE(FitLandmarkTrack(frames, {0.0, 0.1, 0.1}, 30, Options(), nullptr));
  EXPECT_FALSE(FitLandmarkTrack(frames, Times(3, 30), 0, Options(), nullptr));
}

std::string FaceLine(float value = 0.5f) {
  std::string line;
  for (int i = 0; i < 3 * kFaceMeshLandmarks; ++i) line += (i ? " " : "") + std::to_string(value);
  return line + "\n";
}

TEST(LandmarkStreamTest, ParsesFramesInPiecesAndNan) {
  std::string text =
      "frame 0 1\n" + FaceLine() + "frame 1 0\nframe 2 2\n" + FaceLine(0.25f) + FaceLine();
  text.replace(text.find("0.250000"), 8, "nan");
  LandmarkStreamParser parser("out");
  for (size_t i = 0; i < text.size(); i += 777) ASSERT_TRUE(parser.Feed(text.substr(i, 777)));
  Result<std::vector<LandmarkFrame>> frames = parser.Finish();
  ASSERT_TRUE(frames) << frames.error().ToString();
  ASSERT_EQ(frames->size(), 3u);
  EXPECT_EQ((*frames)[1].faces.size(), 0u);
  ASSERT_EQ((*frames)[2].faces.size(), 2u);
  EXPECT_TRUE(std::isnan((*frames)[2].faces[0][0]));
  EXPECT_FLOAT_EQ((*frames)[2].faces[0][1], 0.25f);
}

TEST(LandmarkStreamTest, EachDefectIsALocatedError) {
  const std::string face = FaceLine();
  std::string short_face = face.substr(0, face.rfind(' ')) + "\n";
  struct Case {
    std::string text;
    std::string expect;
  } cases[] = {
      {"hello\n", "line 1: expected 'frame INDEX FACES'"},
      {"frame 1 0\n", "line 1: frame index '1', expected 0"},
      {"frame 0 9\n", "face count '9' not in [0, 8]"},
      {"frame 0 -1\n", "face count '-1'"},
      {"frame 0 1\n" + short_face, "line 2: 1403 landmark coordinates, expected 1404"},
      {"frame 0 1\n" + face.substr(0, face.size() - 1) + " 1\n", "more than 1404"},
      {"frame 0 1\nx" + face, "coordinate 1 'x0.500000' is not a number"},
      {"frame 0 1\ninf" + face.substr(8), "coordinate 1 'inf' is not a number"},
      {"frame 0 2\n" + face, "output ends inside frame 0"},
  };
  for (const Case& c : cases) {
    Result<std::vector<LandmarkFrame>> frames = ParseLandmarkStream(c.text, "out");
    ASSERT_FALSE(frames) << c.expect;
    EXPECT_NE(frames.error().ToString().find(c.expect), std::string::npos)
        << frames.error().ToString();
    EXPECT_NE(frames.error().ToString().find("out"), std::string::npos);
  }
}

TEST(VideoDetectTest, ContainersByTheirBytes) {
  EXPECT_TRUE(LooksLikeVideo(std::string("\0\0\0\x20"
                                         "ftypisom",
                                         12),
                             ""));
  EXPECT_TRUE(LooksLikeVideo("\x1A\x45\xDF\xA3 webm", ""));
  EXPECT_TRUE(LooksLikeVideo(std::string_view("RIFF\x10\0\0\0AVI LIST", 16), ""));
  EXPECT_FALSE(LooksLikeVideo(std::string_view("RIFF\x10\0\0\0WAVEfmt ", 16), ".wav"));
  EXPECT_FALSE(LooksLikeVideo("HIERARCHY", ".bvh"));
  EXPECT_TRUE(LooksLikeVideo("anything", ".webm"));
}

}  // namespace
}  // namespace headmotion::motion
