// The ball head shows each rotation and translation the way head_track.h defines it, seen from
// the front: found by the colours of the nose and the eyes in the rendered pixels.
#include "headmotion/render/ball_head.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "headmotion/motion/head_track.h"
#include "support/lsan_fontconfig.h"
#include "support/test_support.h"

namespace headmotion::render {
namespace {

using headmotion::testing::kRadiansPerDegree;

struct Blob {
  double x = 0, y = 0;
  int count = 0;
};

// A render with the map of the part seen through each pixel.
struct Frame {
  Image image;
  std::vector<BallHeadPart> parts;
};

Frame Render(const HeadPose& pose, int w = 640, int h = 480, BallHeadOptions options = {}) {
  BallHeadRenderer renderer(w, h, options);
  Frame f{Image(w, h), {}};
  renderer.Render(pose, &f.image, 0, 0, &f.parts);
  return f;
}

Blob Find(const Frame& f, BallHeadPart part) {
  Blob b;
  for (int y = 0; y < f.image.height; ++y) {
    for (int x = 0; x < f.image.width; ++x) {
      if (f.parts[static_cast<size_t>(y) * f.image.width + x] != part) continue;
      b.x += x + 0.5;
      b.y += y + 0.5;
      ++b.count;
    }
  }
  if (b.count > 0) {
    b.x /= b.count;
    b.y /= b.count;
  }
  return b;
}

// Mean green / red of the pixels showing `part`.
double GreenToRed(const Frame& f, BallHeadPart part) {
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < f.parts.size(); ++i) {
    if (f.parts[i] != part) continue;
    const uint8_t* p = f.image.rgb.data() + 3 * i;
    if (p[0] < 40) continue;
    sum += static_cast<double>(p[1]) / p[0];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

HeadPose Angles(double yaw_deg, double pitch_deg, double roll_deg) {
  HeadPose pose;
  pose.rotation = motion::FromYawPitchRoll(
      {yaw_deg * kRadiansPerDegree, pitch_deg * kRadiansPerDegree, roll_deg * kRadiansPerDegree});
  return pose;
}

const BallHeadPart kNose = BallHeadPart::kNose;

TEST(BallHeadTest, NeutralHeadFacesTheCameraCentred) {
  Frame f = Render({});
  Blob nose = Find(f, kNose);
  ASSERT_GT(nose.count, 300);
  EXPECT_NEAR(nose.x, 320.0, 0.5);
  // The projected nose tip lies inside the nose blob.
  BallHeadRenderer renderer(640, 480, {});
  Eigen::Vector2d tip = renderer.Project(NoseTipLocal());
  EXPECT_NEAR(tip.x(), nose.x, 0.5);
  EXPECT_NEAR(tip.y(), nose.y, 3.0);
  // The subject's left eye on the image's right, mirror images about the centre, above the
  // nose; the ears at the sides.
  Blob left = Find(f, BallHeadPart::kLeftEye), right = Find(f, BallHeadPart::kRightEye);
  ASSERT_GT(left.count, 100);
  EXPECT_EQ(left.count, right.count);
  EXPECT_GT(left.x, 320.0 + 20);
  EXPECT_NEAR(left.x - 320.0, 320.0 - right.x, 0.5);
  EXPECT_NEAR(left.y, right.y, 0.5);
  EXPECT_LT(left.y, nose.y - 10);
  EXPECT_GT(Find(f, BallHeadPart::kLeftEar).x, left.x + 40);
  EXPECT_LT(Find(f, BallHeadPart::kRightEar).x, right.x - 40);
  // Below: mouth, neck, the shoulders (drawn once into the background).
  EXPECT_GT(Find(f, BallHeadPart::kMouth).y, nose.y + 10);
  EXPECT_GT(Find(f, BallHeadPart::kNeck).y, Find(f, BallHeadPart::kMouth).y);
  EXPECT_GT(Find(f, BallHeadPart::kTorso).y, Find(f, BallHeadPart::kNeck).y);
  EXPECT_LT(Find(f, BallHeadPart::kHair).y, left.y);
  // The colours tell the parts apart: the nose redder than the skin, the eyes dark.
  EXPECT_LT(GreenToRed(f, kNose), GreenToRed(f, BallHeadPart::kSkull) - 0.1);
  const uint8_t* eye = f.image.pixel(static_cast<int>(left.x), static_cast<int>(left.y + 4));
  EXPECT_LT(eye[0] + eye[1] + eye[2], 120);
}

TEST(BallHeadTest, PositiveYawTurnsTheNoseToTheViewersRight) {
  const Blob neutral = Find(Render({}), kNose);
  const Frame left_frame = Render(Angles(25, 0, 0));  // Toward the subject's left.
  const Blob left_turn = Find(left_frame, kNose);
  const Blob right_turn = Find(Render(Angles(-25, 0, 0)), kNose);  // Toward the subject's right.
  ASSERT_GT(left_turn.count, 100);
  ASSERT_GT(right_turn.count, 100);
  EXPECT_GT(left_turn.x, neutral.x + 20);
  EXPECT_LT(right_turn.x, neutral.x - 20);
  EXPECT_NEAR(left_turn.x - neutral.x, neutral.x - right_turn.x, 0.5);
  EXPECT_NEAR(left_turn.y, neutral.y, 3.0);
  // The far (left) ear turns out of sight, the near one stays.
  EXPECT_LT(Find(left_frame, BallHeadPart::kLeftEar).count,
            Find(left_frame, BallHeadPart::kRightEar).count / 2);
}

TEST(BallHeadTest, PositivePitchNodsTheNoseDown) {
  const Blob neutral = Find(Render({}), kNose);
  const Blob down = Find(Render(Angles(0, 20, 0)), kNose);
  const Blob up = Find(Render(Angles(0, -20, 0)), kNose);
  EXPECT_GT(down.y, neutral.y + 15);
  EXPECT_LT(up.y, neutral.y - 15);
  EXPECT_NEAR(down.x, neutral.x, 0.5);
}

TEST(BallHeadTest, PositiveRollTiltsTheTopTowardTheViewersLeft) {
  // The top moving to the image's left turns the face counter-clockwise on screen: the eye on
  // the image's right (the subject's left eye) rises, the other sinks.
  Frame f = Render(Angles(0, 0, 20));
  Blob image_left = Find(f, BallHeadPart::kRightEye), image_right = Find(f, BallHeadPart::kLeftEye);
  ASSERT_GT(image_left.count, 50);
  ASSERT_GT(image_right.count, 50);
  EXPECT_LT(image_right.y, image_left.y - 10);
  // About the pivot below the skull, so the nose swings to the image's left too.
  EXPECT_LT(Find(f, kNose).x, 320.0 - 10);
  Frame opposite = Render(Angles(0, 0, -20));
  EXPECT_GT(Find(opposite, BallHeadPart::kLeftEye).y,
            Find(opposite, BallHeadPart::kRightEye).y + 10);
}

TEST(BallHeadTest, TranslationMovesTheHeadInMetres) {
  const BallHeadOptions options;
  const double px_per_m = 480.0 / options.view_height_m;
  const Blob neutral = Find(Render({}), kNose);
  HeadPose pose;
  pose.translation_m = Eigen::Vector3d(0.05, 0.0, 0.0);  // 5 cm to the subject's left.
  Blob moved = Find(Render(pose), kNose);
  // The nose lies in front of the plane z = 0, so perspective enlarges the move a little.
  EXPECT_GT(moved.x - neutral.x, 0.05 * px_per_m);
  EXPECT_LT(moved.x - neutral.x, 0.05 * px_per_m * 1.2);
  pose.translation_m = Eigen::Vector3d(0.0, 0.04, 0.0);  // Up.
  moved = Find(Render(pose), kNose);
  EXPECT_LT(moved.y, neutral.y - 0.04 * px_per_m);
  // Toward the camera: larger.
  pose.translation_m = Eigen::Vector3d(0.0, 0.0, 0.15);
  EXPECT_GT(Find(Render(pose), kNose).count, neutral.count * 1.2);
  // The shoulders stay (translation reads against them): the bottom rows, below the neck, are
  // the same.
  pose.translation_m = Eigen::Vector3d(0.05, 0.0, 0.0);
  const Frame moved_frame = Render(pose), rest_frame = Render({});
  const size_t bottom = static_cast<size_t>(440) * 640;
  EXPECT_TRUE(std::equal(rest_frame.parts.begin() + bottom, rest_frame.parts.end(),
                         moved_frame.parts.begin() + bottom));
  EXPECT_EQ(rest_frame.parts[479 * 640 + 320], BallHeadPart::kTorso);
  // The gain scales the move.
  BallHeadOptions doubled;
  doubled.translation_gain = 2.0;
  pose.translation_m = Eigen::Vector3d(0.025, 0.0, 0.0);
  const double x_doubled = Find(Render(pose, 640, 480, doubled), kNose).x;
  pose.translation_m = Eigen::Vector3d(0.05, 0.0, 0.0);
  EXPECT_NEAR(x_doubled, Find(Render(pose), kNose).x, 0.5);
}

TEST(BallHeadTest, InvalidPoseDrawsOnlyTheBackground) {
  BallHeadRenderer renderer(320, 240, {});
  Image image(320, 240);
  HeadPose pose;
  pose.valid = false;
  renderer.Render(pose, &image, 0, 0);
  EXPECT_EQ(image.rgb, renderer.background().rgb);
  renderer.Render({}, &image, 0, 0);
  EXPECT_NE(image.rgb, renderer.background().rgb);
}

TEST(BallHeadTest, DrawsIntoAPanelOfALargerImageOnly) {
  BallHeadRenderer renderer(200, 160, {});
  Image image(500, 300);
  std::fill(image.rgb.begin(), image.rgb.end(), uint8_t{7});
  renderer.Render(Angles(10, 5, 0), &image, 250, 100);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const bool inside = x >= 250 && x < 450 && y >= 100 && y < 260;
      const uint8_t* p = image.pixel(x, y);
      const bool untouched = p[0] == 7 && p[1] == 7 && p[2] == 7;
      ASSERT_EQ(untouched, !inside) << x << "," << y;
    }
  }
  // The panel holds the same picture as a standalone render.
  Image alone = Render(Angles(10, 5, 0), 200, 160).image;
  for (int y = 0; y < 160; ++y) {
    ASSERT_EQ(0, std::memcmp(image.pixel(250, 100 + y), alone.pixel(0, y), 200 * 3)) << y;
  }
}

TEST(BallHeadTest, HeadScalesWithThePanel) {
  const int small = Find(Render({}, 320, 240), kNose).count;
  const int large = Find(Render({}, 640, 480), kNose).count;
  EXPECT_NEAR(large, 4 * small, 0.05 * large);
  // A portrait panel fits the view's height to its width.
  Blob portrait = Find(Render({}, 240, 480), kNose);
  EXPECT_NEAR(portrait.count, Find(Render({}, 240, 240), kNose).count, 0.02 * portrait.count);
  EXPECT_NEAR(portrait.x, 120.0, 0.5);
}

TEST(BallHeadTest, AntialiasingOnlySoftensEdges) {
  BallHeadOptions plain;
  plain.antialias = false;
  Image hard = Render(Angles(15, 10, 5), 640, 480, plain).image;
  Image soft = Render(Angles(15, 10, 5)).image;
  int changed = 0, total = 0;
  for (size_t i = 0; i < hard.rgb.size(); i += 3) {
    total += hard.rgb[i] != soft.rgb[i] || hard.rgb[i + 1] != soft.rgb[i + 1];
    changed += hard.rgb[i] != soft.rgb[i];
  }
  // Edges are a few thousand pixels of the 307200.
  EXPECT_GT(total, 500);
  EXPECT_LT(total, 15000);
  EXPECT_GT(changed, 0);
}

TEST(BallHeadTest, EncodesPng) {
  Image image = Render({}, 64, 48).image;
  Result<std::string> png = EncodePng(image);
  ASSERT_TRUE(png.ok());
  ASSERT_GT(png->size(), 24u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // IHDR width and height, big-endian.
  auto be32 = [&](size_t at) {
    return (static_cast<uint32_t>(static_cast<uint8_t>((*png)[at])) << 24) |
           (static_cast<uint32_t>(static_cast<uint8_t>((*png)[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<uint8_t>((*png)[at + 2])) << 8) |
           static_cast<uint32_t>(static_cast<uint8_t>((*png)[at + 3]));
  };
  EXPECT_EQ(be32(16), 64u);
  EXPECT_EQ(be32(20), 48u);
}

}  // namespace
}  // namespace headmotion::render
