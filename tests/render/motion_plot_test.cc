// The rotation figure: its panels, size, formats and errors.
#include "headmotion/render/motion_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "headmotion/pitch/tracker.h"
#include "support/lsan_fontconfig.h"
#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion::render {
namespace {

motion::HeadTrack Swaying(bool translation) {
  motion::HeadTrack t;
  t.fps = 30;
  for (int i = 0; i < 60; ++i) {
    t.rotations.push_back(motion::FromYawPitchRoll({0.3 * std::sin(i * 0.1), 0.1, -0.05}));
    if (translation) t.translations_m.push_back({0.01 * std::sin(i * 0.2), 0.0, 0.0});
  }
  return t;
}

uint32_t BigEndian32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<uint8_t>(bytes[at + i]);
  return v;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MotionPlotTest, PngOfTheRequestedOrDefaultSize) {
  MotionPlotOptions options;
  options.width_px = 1000;
  options.height_px = 500;
  auto png = RenderMotionFigure(Swaying(false), nullptr, ImageFormat::kPng, options);
  ASSERT_TRUE(png.ok()) << png.error().ToString();
  ASSERT_GT(png->size(), 2000u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(BigEndian32(*png, 16), 1000u);
  EXPECT_EQ(BigEndian32(*png, 20), 500u);
  // Default: 900 px wide for 2 s; one panel, then one more for the translation.
  auto one = RenderMotionFigure(Swaying(false), nullptr, ImageFormat::kPng, {});
  auto two = RenderMotionFigure(Swaying(true), nullptr, ImageFormat::kPng, {});
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(BigEndian32(*one, 16), 900u);
  EXPECT_EQ(BigEndian32(*one, 20), 58u + 58u + 260u);
  EXPECT_EQ(BigEndian32(*two, 20), 58u + 58u + 78u + 2 * 260u);
}

TEST(MotionPlotTest, SvgHasTheThreeCurvesAndThePitchPanel) {
  auto svg = RenderMotionFigure(Swaying(false), nullptr, ImageFormat::kSvg, {});
  ASSERT_TRUE(svg.ok());
  EXPECT_EQ(svg->rfind("<?xml", 0), 0u);
  EXPECT_NE(svg->find("width=\"900pt\""), std::string::npos);
  // Yaw, pitch and roll: a curve and a legend swatch each, in their colours.
  EXPECT_EQ(Count(*svg, "rgb(10%,35%,75%)"), 2);
  EXPECT_EQ(Count(*svg, "rgb(85%,33%,10%)"), 2);
  EXPECT_EQ(Count(*svg, "rgb(10%,58%,30%)"), 2);

  // With speech: its segmented pitch below, the onsets marked in the rotation panel.
  auto voice = testing::SynthVoice(16000, 2.0, [](double t) {
    return (t > 0.2 && t < 0.8) || (t > 1.1 && t < 1.7) ? 150.0 + 30 * t : 0.0;
  });
  audio::Signal signal;
  signal.sample_rate = 16000;
  signal.samples = voice;
  auto pitch = pitch::TrackPitch(signal, {});
  ASSERT_TRUE(pitch.ok());
  auto segments = prosody::SegmentPitch(*pitch, {});
  ASSERT_TRUE(segments.ok());
  ASSERT_GE(segments->segments().size(), 2u);
  auto with_pitch = RenderMotionFigure(Swaying(false), &*segments, ImageFormat::kSvg, {});
  ASSERT_TRUE(with_pitch.ok());
  EXPECT_GT(with_pitch->size(), svg->size());
  EXPECT_NE(with_pitch->find("height=\"" + std::to_string(58 + 58 + 78 + 2 * 260) + "pt\""),
            std::string::npos);
  EXPECT_GT(Count(*with_pitch, "rgb(75%,10%,15%)"), 0);  // Phrase boundaries.
}

TEST(MotionPlotTest, Errors) {
  motion::HeadTrack bad = Swaying(false);
  bad.fps = 0;
  EXPECT_FALSE(RenderMotionFigure(bad, nullptr, ImageFormat::kPng, {}).ok());
  MotionPlotOptions tiny;
  tiny.width_px = 100;
  EXPECT_FALSE(RenderMotionFigure(Swaying(false), nullptr, ImageFormat::kPng, tiny).ok());
  auto dir = testing::TempDir();
  EXPECT_FALSE(WriteMotionFigure(Swaying(false), nullptr, (dir / "a.pdf").string(), {}).ok());
  EXPECT_FALSE(
      WriteMotionFigure(Swaying(false), nullptr, (dir / "no" / "a.png").string(), {}).ok());
  ASSERT_TRUE(WriteMotionFigure(Swaying(false), nullptr, (dir / "a.png").string(), {}).ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "a.png"));
}

}  // namespace
}  // namespace headmotion::render
