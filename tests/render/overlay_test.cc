// The coverage masks and text overlays of render/overlay.h: what a drawing covers, how it is
// blended into a packed RGB image (opacity, clipping at the image's edges), and where text lands
// for each anchor.
#include "render/overlay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <string>

#include "support/lsan_fontconfig.h"

namespace headmotion::render {
namespace {

void FillRect(cairo_t* cr, double x, double y, double w, double h) {
  cairo_rectangle(cr, x, y, w, h);
  cairo_fill(cr);
}

int ChangedPixels(const Image& image) {
  int n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      if (p[0] != 0 || p[1] != 0 || p[2] != 0) ++n;
    }
  return n;
}

// Horizontal extent [min, max] of the covered pixels of a mask, in target coordinates.
std::pair<int, int> CoveredColumns(const Mask& mask) {
  int lo = INT_MAX, hi = INT_MIN;
  for (const auto& [offset, a] : mask.coverage) {
    lo = std::min(lo, mask.x0 + offset % mask.width);
    hi = std::max(hi, mask.x0 + offset % mask.width);
  }
  return {lo, hi};
}

TEST(DrawMask, KeepsExactlyTheCoveredPixels) {
  const Mask mask = DrawMask(10, 20, 16, 12, [](cairo_t* cr) { FillRect(cr, 2, 3, 4, 5); });
  EXPECT_EQ(mask.x0, 10);
  EXPECT_EQ(mask.y0, 20);
  ASSERT_EQ(mask.coverage.size(), 20u);
  for (const auto& [offset, a] : mask.coverage) {
    const int x = offset % mask.width, y = offset / mask.width;
    EXPECT_GE(x, 2);
    EXPECT_LT(x, 6);
    EXPECT_GE(y, 3);
    EXPECT_LT(y, 8);
    EXPECT_EQ(a, 255);
  }
}

TEST(DrawMask, EdgesBetweenPixelsArePartialCoverage) {
  // Half of each pixel of column 1 is covered.
  const Mask mask = DrawMask(0, 0, 4, 1, [](cairo_t* cr) { FillRect(cr, 0.5, 0, 1, 1); });
  ASSERT_EQ(mask.coverage.size(), 2u);
  for (const auto& [offset, a] : mask.coverage) EXPECT_NEAR(a, 128, 1) << offset;
}

TEST(DrawMask, NothingDrawnOrNoAreaGivesAnEmptyMask) {
  EXPECT_TRUE(DrawMask(0, 0, 8, 8, [](cairo_t*) {}).coverage.empty());
  bool called = false;
  const Mask none = DrawMask(0, 0, 0, 5, [&](cairo_t*) { called = true; });
  EXPECT_TRUE(none.coverage.empty());
  EXPECT_FALSE(called);
  EXPECT_EQ(DrawMask(0, 0, -3, 5, [](cairo_t*) {}).width, 0);
}

TEST(Blend, FullOpacityPaintsTheColourAndHalfMixesIt) {
  const Mask mask = DrawMask(1, 1, 2, 2, [](cairo_t* cr) { cairo_paint(cr); });
  Image full(4, 4);
  Blend(mask, {255, 128, 0}, 1.0, &full);
  EXPECT_EQ(ChangedPixels(full), 4);
  const uint8_t* p = full.pixel(2, 2);
  EXPECT_EQ(p[0], 255);
  EXPECT_EQ(p[1], 128);
  EXPECT_EQ(p[2], 0);
  EXPECT_EQ(full.pixel(0, 0)[0], 0);
  Image half(4, 4);
  Blend(mask, {200, 100, 50}, 0.5, &half);
  EXPECT_NEAR(half.pixel(1, 1)[0], 100, 1);
  EXPECT_NEAR(half.pixel(1, 1)[1], 50, 1);
  EXPECT_NEAR(half.pixel(1, 1)[2], 25, 1);
  // Opacity is clamped to 0..1.
  Image none(4, 4);
  Blend(mask, {255, 255, 255}, -2.0, &none);
  EXPECT_EQ(ChangedPixels(none), 0);
  Image over(4, 4);
  Blend(mask, {255, 255, 255}, 7.0, &over);
  EXPECT_EQ(over.pixel(1, 2)[1], 255);
}

TEST(Blend, BlendsOverWhatIsThere) {
  Image image(1, 1);
  image.pixel(0, 0)[0] = 100;
  const Mask mask = DrawMask(0, 0, 1, 1, [](cairo_t* cr) { cairo_paint(cr); });
  Blend(mask, {0, 0, 0}, 0.25, &image);
  EXPECT_NEAR(image.pixel(0, 0)[0], 75, 1);
}

TEST(Blend, MasksOverTheImageEdgesAreClipped) {
  const auto paint = [](cairo_t* cr) { cairo_paint(cr); };
  Image image(10, 10);
  Blend(DrawMask(7, 8, 6, 6, paint), {9, 9, 9}, 1.0, &image);  // 3 x 2 pixels inside.
  EXPECT_EQ(ChangedPixels(image), 6);
  Blend(DrawMask(-4, -4, 5, 6, paint), {9, 9, 9}, 1.0, &image);  // 1 x 2 inside.
  EXPECT_EQ(ChangedPixels(image), 8);
  Blend(DrawMask(50, 2, 4, 4, paint), {9, 9, 9}, 1.0, &image);  // Wholly outside.
  Blend(DrawMask(2, -20, 4, 4, paint), {9, 9, 9}, 1.0, &image);
  EXPECT_EQ(ChangedPixels(image), 8);
}

TEST(Text, WidthGrowsWithTheTextAndTheSize) {
  TextStyle style;
  EXPECT_EQ(TextWidth("", style), 0.0);
  const double one = TextWidth("m", style);
  const double three = TextWidth("mmm", style);
  EXPECT_GT(one, 0.0);
  EXPECT_NEAR(three, 3.0 * one, 0.5);
  TextStyle large = style;
  large.size_px = 28.0;
  EXPECT_NEAR(TextWidth("mmm", large) / three, 2.0, 0.1);  // Up to the hinting.
}

TEST(Text, EmptyTextDrawsNothing) {
  TextStyle style;
  style.box_opacity = 1.0;
  const TextOverlay t = MakeText(5, 20, "", style);
  EXPECT_TRUE(t.glyphs.coverage.empty());
  EXPECT_TRUE(t.box.coverage.empty());
  Image image(40, 40);
  DrawText(&image, 5, 20, "", style);
  EXPECT_EQ(ChangedPixels(image), 0);
}

TEST(Text, TheAnchorPlacesTheLine) {
  TextStyle style;
  style.size_px = 20.0;
  const std::string text = "headmotion";
  const double width = TextWidth(text, style);
  const auto [left_lo, left_hi] = CoveredColumns(MakeText(100, 50, text, style).glyphs);
  style.align = 1.0;
  const auto [right_lo, right_hi] = CoveredColumns(MakeText(100, 50, text, style).glyphs);
  style.align = 0.5;
  const auto [mid_lo, mid_hi] = CoveredColumns(MakeText(100, 50, text, style).glyphs);
  EXPECT_NEAR(left_lo, 100, 3);  // Starts at x.
  EXPECT_NEAR(right_hi, 100, 3);  // Ends at x.
  EXPECT_NEAR(0.5 * (mid_lo + mid_hi), 100, 3);  // Centred on x.
  EXPECT_NEAR(left_hi - left_lo, width, 4);
  EXPECT_NEAR(left_lo - right_lo, width, 1);
}

TEST(Text, GlyphsSitOnTheBaseline) {
  TextStyle style;
  style.size_px = 20.0;
  const TextOverlay t = MakeText(10, 60, "HIH", style);  // No descenders.
  ASSERT_FALSE(t.glyphs.coverage.empty());
  int top = INT_MAX, bottom = INT_MIN;
  for (const auto& [offset, a] : t.glyphs.coverage) {
    top = std::min(top, t.glyphs.y0 + offset / t.glyphs.width);
    bottom = std::max(bottom, t.glyphs.y0 + offset / t.glyphs.width);
  }
  EXPECT_NEAR(bottom, 59, 1);
  EXPECT_GT(60 - top, 10);  // Capital height of a 20 px font.
  EXPECT_LT(60 - top, 20);
}

TEST(Text, TheBoxIsDrawnOnlyWhenItIsVisibleAndSitsBehindTheGlyphs) {
  TextStyle style;
  style.color = {255, 255, 255};
  EXPECT_TRUE(MakeText(5, 20, "box", style).box.coverage.empty());
  style.box = {0, 0, 255};
  style.box_opacity = 1.0;
  const TextOverlay t = MakeText(5, 20, "box", style);
  EXPECT_GT(t.box.coverage.size(), t.glyphs.coverage.size());
  Image image(60, 40);
  Blend(t, &image);
  // Every glyph pixel fully covered is white: the glyphs are blended after the box.
  int white = 0, blue = 0;
  for (const auto& [offset, a] : t.glyphs.coverage) {
    if (a != 255) continue;
    const uint8_t* p =
        image.pixel(t.glyphs.x0 + offset % t.glyphs.width, t.glyphs.y0 + offset / t.glyphs.width);
    EXPECT_EQ(p[0], 255);
    EXPECT_EQ(p[2], 255);
    ++white;
  }
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      if (p[0] == 0 && p[1] == 0 && p[2] == 255) ++blue;
    }
  EXPECT_GT(white, 0);
  EXPECT_GT(blue, white);
}

TEST(Text, DrawTextIsMakeTextThenBlend) {
  TextStyle style;
  style.color = {250, 200, 10};
  style.bold = true;
  Image drawn(80, 30), blended(80, 30);
  DrawText(&drawn, 4, 20, "frame 12", style);
  Blend(MakeText(4, 20, "frame 12", style), &blended);
  EXPECT_EQ(drawn.rgb, blended.rgb);
  EXPECT_GT(ChangedPixels(drawn), 20);
}

}  // namespace
}  // namespace headmotion::render
