// Coverage masks drawn with cairo and blended into packed RGB images: text, and the thin
// reference lines drawn over the head. cairo has no packed 24-bit format, so shapes are drawn
// into an 8-bit alpha surface and composited here.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "headmotion/render/ball_head.h"
#include "render/cairo_library.h"

namespace headmotion::render {

// A cairo write function (cairo_surface_write_to_png_stream, the SVG surface's stream) that
// appends the bytes to the std::string `closure` points to.
cairo_status_t AppendCairoBytes(void* closure, const unsigned char* data, unsigned int length);

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
};

// Sparse coverage: (pixel offset within the mask's area, coverage 1..255).
struct Mask {
  int x0 = 0, y0 = 0;  // Position of the area in the target (pixels).
  int width = 0, height = 0;
  std::vector<std::pair<int32_t, uint8_t>> coverage;
};

// Draws with `draw` into a width x height alpha surface and keeps the covered pixels. The
// surface's origin is placed at (x0, y0) of the target.
Mask DrawMask(int x0, int y0, int width, int height, const std::function<void(cairo_t*)>& draw);

// Blends `color` into `image` (clipped to the image) with the mask's coverage times `opacity`.
void Blend(const Mask& mask, const Rgb8& color, double opacity, Image* image);

struct TextStyle {
  double size_px = 14.0;
  bool bold = false;
  Rgb8 color;
  // Horizontal anchor: 0 = x is the left end, 0.5 = the centre, 1 = the right end.
  double align = 0.0;
  // Paints a rounded box of this colour behind the text when box_opacity > 0.
  Rgb8 box;
  double box_opacity = 0.0;
};

// A line of text ready to blend (drawn once, blended on every frame).
struct TextOverlay {
  Mask box;
  Mask glyphs;
  TextStyle style;
};

// The line of text whose baseline starts at (x, y) per the style's anchor.
TextOverlay MakeText(double x, double y, const std::string& text, const TextStyle& style);
void Blend(const TextOverlay& text, Image* image);

// MakeText then Blend.
void DrawText(Image* image, double x, double y, const std::string& text, const TextStyle& style);

// Width of the text in pixels (the advance) at the style's size.
double TextWidth(const std::string& text, const TextStyle& style);

}  // namespace headmotion::render
