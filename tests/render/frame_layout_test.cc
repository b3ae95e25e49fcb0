// Side-by-side panels with labels, readouts and the time stamp; tracks on one timeline.
#include "headmotion/render/frame_layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "support/lsan_fontconfig.h"
#include "support/test_support.h"

namespace headmotion::render {
namespace {

using headmotion::testing::kRadiansPerDegree;

HeadPose Yawed(double degrees) {
  HeadPose pose;
  pose.rotation = motion::FromYawPitchRoll({degrees * kRadiansPerDegree, 0, 0});
  return pose;
}

// Pixels that differ between two images inside a rectangle.
int Differences(const Image& a, const Image& b, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) n += std::memcmp(a.pixel(x, y), b.pixel(x, y), 3) != 0;
  }
  return n;
}

TEST(FrameLayoutTest, EqualPanelsLeftToRight) {
  auto frames = FrameRenderer::Create(961, 480, {"a", "b", "c"}, {});
  ASSERT_TRUE(frames.ok()) << frames.error().ToString();
  ASSERT_EQ(frames->panels().size(), 3u);
  int x = 0;
  for (const PanelRect& p : frames->panels()) {
    EXPECT_EQ(p.x, x);
    EXPECT_GE(p.width, 320);
    EXPECT_LE(p.width, 321);
    EXPECT_EQ(p.height, 480);
    x += p.width;
  }
  EXPECT_EQ(x, 961);
}

TEST(FrameLayoutTest, EachPanelShowsItsOwnPose) {
  FrameLayoutOptions options;
  options.show_angles = false;
  options.show_time = false;
  auto frames = FrameRenderer::Create(960, 480, {"", "", ""}, options);
  ASSERT_TRUE(frames.ok());
  Image neutral(960, 480), turned(960, 480);
  std::vector<HeadPose> rest(3), one_turned = {HeadPose{}, Yawed(30), HeadPose{}};
  frames->Render(rest, 0.0, &neutral);
  frames->Render(one_turned, 0.0, &turned);
  // Only the middle panel changes, and it shows what a standalone renderer draws there.
  EXPECT_EQ(Differences(neutral, turned, 0, 0, 320, 480), 0);
  EXPECT_EQ(Differences(neutral, turned, 641, 0, 960, 480), 0);
  EXPECT_GT(Differences(neutral, turned, 320, 0, 640, 480), 2000);
  BallHeadRenderer alone(320, 480, options.head);
  Image single(320, 480);
  alone.Render(Yawed(30), &single, 0, 0);
  // Columns 1 .. 318 of the panel (its edges hold the separators).
  for (int y = 0; y < 480; y += 7) {
    ASSERT_EQ(0, std::memcmp(turned.pixel(321, y), single.pixel(1, y), 318 * 3)) << y;
  }
  // A separator between panels.
  const uint8_t* sep = turned.pixel(320, 10);
  EXPECT_LT(sep[0] + sep[1] + sep[2], 300);
}

TEST(FrameLayoutTest, LabelsReadoutsAndTimeStampAreDrawn) {
  FrameLayoutOptions bare;
  bare.show_angles = false;
  bare.show_time = false;
  auto plain = FrameRenderer::Create(640, 480, {""}, bare);
  auto labelled = FrameRenderer::Create(640, 480, {"captured take"}, bare);
  auto full = FrameRenderer::Create(640, 480, {"captured take"}, {});
  ASSERT_TRUE(plain.ok() && labelled.ok() && full.ok());
  std::vector<HeadPose> pose = {Yawed(10)};
  Image a(640, 480), b(640, 480), c(640, 480), d(640, 480);
  plain->Render(pose, 1.0, &a);
  labelled->Render(pose, 1.0, &b);
  full->Render(pose, 1.0, &c);
  full->Render(pose, 2.5, &d);
  // The label at the top left only.
  EXPECT_GT(Differences(a, b, 0, 0, 320, 50), 200);
  EXPECT_EQ(Differences(a, b, 0, 50, 640, 480), 0);
  // The readout at the bottom left, the time stamp at the bottom right.
  EXPECT_GT(Differences(b, c, 0, 380, 200, 480), 300);
  EXPECT_GT(Differences(b, c, 520, 440, 640, 480), 100);
  EXPECT_EQ(Differences(b, c, 200, 0, 520, 480), 0);
  // Only the time stamp changes with the time.
  EXPECT_GT(Differences(c, d, 520, 440, 640, 480), 20);
  EXPECT_EQ(Differences(c, d, 0, 0, 520, 480), 0);
}

TEST(FrameLayoutTest, MissingSampleSaysNoData) {
  auto frames = FrameRenderer::Create(640, 480, {"x"}, {});
  ASSERT_TRUE(frames.ok());
  HeadPose gap;
  gap.valid = false;
  Image with_head(640, 480), without(640, 480);
  frames->Render(std::vector<HeadPose>{HeadPose{}}, 0.0, &with_head);
  frames->Render(std::vector<HeadPose>{gap}, 0.0, &without);
  // No head (its skin colour is gone from the centre), the text drawn there instead.
  const uint8_t* centre = without.pixel(300, 150);
  const uint8_t* skin = with_head.pixel(300, 150);
  EXPECT_GT(skin[0], skin[2] + 40);
  EXPECT_LT(std::abs(centre[0] - centre[2]), 30);
  BallHeadRenderer head(640, 480, {});
  EXPECT_GT(Differences(without, head.background(), 200, 220, 440, 260), 100);
}

TEST(FrameLayoutTest, RejectsBadLayouts) {
  EXPECT_FALSE(FrameRenderer::Create(640, 480, {}, {}).ok());
  EXPECT_FALSE(FrameRenderer::Create(640, 480, std::vector<std::string>(17, "x"), {}).ok());
  EXPECT_FALSE(FrameRenderer::Create(90, 480, {"a", "b", "c"}, {}).ok());
  EXPECT_FALSE(FrameRenderer::Create(640, 20, {"a"}, {}).ok());
  FrameLayoutOptions bad;
  bad.head.view_height_m = 0;
  EXPECT_FALSE(FrameRenderer::Create(640, 480, {"a"}, bad).ok());
}

TEST(FrameLayoutTest, FormatsAngles) {
  EXPECT_EQ(FormatAngles(motion::FromYawPitchRoll(
                {10 * kRadiansPerDegree, -5 * kRadiansPerDegree, 2.5 * kRadiansPerDegree})),
            "yaw +10.0\u00b0  pitch -5.0\u00b0  roll +2.5\u00b0");
}

motion::HeadTrack Track(double fps, int frames, double start_s, double yaw_step_deg) {
  motion::HeadTrack t;
  t.fps = fps;
  t.start_time_s = start_s;
  for (int i = 0; i < frames; ++i) {
    t.rotations.push_back(motion::FromYawPitchRoll({i * yaw_step_deg * kRadiansPerDegree, 0, 0}));
  }
  return t;
}

TEST(TrackPosesTest, OneTimelineAtTheFirstTracksRate) {
  motion::HeadTrack a = Track(30, 60, 0.0, 1.0);   // 2 s
  motion::HeadTrack b = Track(60, 240, 0.5, 0.5);  // 0.5 .. 4.5 s
  auto poses = TrackPoses::Create({a, b}, 0);
  ASSERT_TRUE(poses.ok()) << poses.error().ToString();
  EXPECT_EQ(poses->fps(), 30);
  EXPECT_EQ(poses->start_time_s(), 0.0);
  EXPECT_EQ(poses->frame_count(), 135);  // 4.5 s at 30 fps.
  EXPECT_NEAR(poses->duration_s(), 4.5, 1e-12);
  // a: frame 30 is 30 degrees; gone after its end.
  EXPECT_NEAR(motion::ToYawPitchRoll(poses->Pose(0, 30).rotation).yaw / kRadiansPerDegree, 30.0,
              1e-6);
  EXPECT_FALSE(poses->Pose(0, 60).valid);
  // b, resampled to 30 fps: at 1.5 s it is 1 s into the track, 60 of its frames = 30 degrees.
  EXPECT_FALSE(poses->Pose(1, 10).valid);  // 0.33 s: before b starts.
  ASSERT_TRUE(poses->Pose(1, 45).valid);
  EXPECT_NEAR(motion::ToYawPitchRoll(poses->Pose(1, 45).rotation).yaw / kRadiansPerDegree, 30.0,
              1e-6);
  // An explicit rate.
  auto at60 = TrackPoses::Create({a, b}, 60);
  ASSERT_TRUE(at60.ok());
  EXPECT_EQ(at60->frame_count(), 270);
}

TEST(TrackPosesTest, TranslationRelativeToTheMeanAndGapsInvalid) {
  motion::HeadTrack t = Track(10, 4, 0.0, 0.0);
  t.translations_m = {{0.1, 0.3, 0}, {0.2, 0.3, 0}, {0.3, 0.3, 0}, {9, 9, 9}};
  t.valid = {1, 1, 1, 0};
  auto poses = TrackPoses::Create({t}, 0);
  ASSERT_TRUE(poses.ok());
  EXPECT_NEAR(poses->Pose(0, 0).translation_m.x(), -0.1, 1e-12);
  EXPECT_NEAR(poses->Pose(0, 1).translation_m.norm(), 0.0, 1e-12);
  EXPECT_FALSE(poses->Pose(0, 3).valid);
}

TEST(TrackPosesTest, RejectsBadInput) {
  EXPECT_FALSE(TrackPoses::Create({}, 0).ok());
  motion::HeadTrack bad = Track(30, 10, 0, 1);
  bad.fps = 0;
  EXPECT_FALSE(TrackPoses::Create({bad}, 0).ok());
  EXPECT_FALSE(TrackPoses::Create({Track(30, 10, 0, 1)}, 5000).ok());
}

}  // namespace
}  // namespace headmotion::render
