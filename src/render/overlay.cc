#include "render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "headmotion/core/atomic_file.h"

namespace headmotion::render {
namespace {

using SurfacePtr = std::unique_ptr<cairo_surface_t, void (*)(cairo_surface_t*)>;
using ContextPtr = std::unique_ptr<cairo_t, void (*)(cairo_t*)>;

void SelectFont(cairo_t* cr, const TextStyle& style) {
  Cairo().cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                                 style.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  Cairo().cairo_set_font_size(cr, style.size_px);
}

}  // namespace

cairo_status_t AppendCairoBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

Result<std::string> EncodePng(const Image& image) {
  if (Status cairo = LoadCairo(); !cairo) return cairo.error();
  SurfacePtr surface(
      Cairo().cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height),
      Cairo().cairo_surface_destroy);
  if (Cairo().cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    return MakeError(ErrorCode::kInternal, "png: cannot create a cairo surface");
  }
  Cairo().cairo_surface_flush(surface.get());
  unsigned char* data = Cairo().cairo_image_surface_get_data(surface.get());
  const int stride = Cairo().cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      const uint32_t v = 0xff000000u | (uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2];
      std::memcpy(data + static_cast<size_t>(y) * static_cast<size_t>(stride) + 4 * x, &v, 4);
    }
  }
  Cairo().cairo_surface_mark_dirty(surface.get());
  std::string bytes;
  if (Cairo().cairo_surface_write_to_png_stream(surface.get(), AppendCairoBytes, &bytes) !=
      CAIRO_STATUS_SUCCESS) {
    return MakeError(ErrorCode::kInternal, "png: cairo could not encode the image");
  }
  return bytes;
}

Status WritePng(const Image& image, const std::string& path) {
  Result<std::string> bytes = EncodePng(image);
  if (!bytes) return bytes.error();
  return WriteFileAtomic(path, *bytes, /*binary=*/true);
}

Mask DrawMask(int x0, int y0, int width, int height, const std::function<void(cairo_t*)>& draw) {
  Mask mask;
  mask.x0 = x0;
  mask.y0 = y0;
  mask.width = std::max(width, 0);
  mask.height = std::max(height, 0);
  if (mask.width == 0 || mask.height == 0) return mask;
  SurfacePtr surface(Cairo().cairo_image_surface_create(CAIRO_FORMAT_A8, mask.width, mask.height),
                     Cairo().cairo_surface_destroy);
  if (Cairo().cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) return mask;
  {
    ContextPtr cr(Cairo().cairo_create(surface.get()), Cairo().cairo_destroy);
    Cairo().cairo_set_source_rgba(cr.get(), 0, 0, 0, 1);
    draw(cr.get());
  }
  Cairo().cairo_surface_flush(surface.get());
  const unsigned char* data = Cairo().cairo_image_surface_get_data(surface.get());
  const int stride = Cairo().cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      uint8_t a = data[static_cast<size_t>(y) * static_cast<size_t>(stride) + x];
      if (a != 0) mask.coverage.emplace_back(y * mask.width + x, a);
    }
  }
  return mask;
}

void Blend(const Mask& mask, const Rgb8& color, double opacity, Image* image) {
  const int scale = static_cast<int>(std::lround(std::clamp(opacity, 0.0, 1.0) * 256.0));
  for (const auto& [offset, a] : mask.coverage) {
    int x = mask.x0 + offset % mask.width;
    int y = mask.y0 + offset / mask.width;
    if (x < 0 || y < 0 || x >= image->width || y >= image->height) continue;
    int w = (a * scale) >> 8;  // 0..255
    uint8_t* p = image->pixel(x, y);
    p[0] = static_cast<uint8_t>((p[0] * (255 - w) + color.r * w + 127) / 255);
    p[1] = static_cast<uint8_t>((p[1] * (255 - w) + color.g * w + 127) / 255);
    p[2] = static_cast<uint8_t>((p[2] * (255 - w) + color.b * w + 127) / 255);
  }
}

double TextWidth(const std::string& text, const TextStyle& style) {
  SurfacePtr surface(Cairo().cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1),
                     Cairo().cairo_surface_destroy);
  ContextPtr cr(Cairo().cairo_create(surface.get()), Cairo().cairo_destroy);
  SelectFont(cr.get(), style);
  cairo_text_extents_t e;
  Cairo().cairo_text_extents(cr.get(), text.c_str(), &e);
  return e.x_advance;
}

TextOverlay MakeText(double x, double y, const std::string& text, const TextStyle& style) {
  TextOverlay overlay;
  overlay.style = style;
  if (text.empty()) return overlay;
  const double width = TextWidth(text, style);
  const double pad = std::ceil(style.size_px * 0.35);
  const double left = x - style.align * width;
  // The mask's area: the line's box with room for descenders and the background box.
  const int mx = static_cast<int>(std::floor(left - pad));
  const int my = static_cast<int>(std::floor(y - style.size_px * 1.05 - pad));
  const int mw = static_cast<int>(std::ceil(width + 2 * pad)) + 2;
  const int mh = static_cast<int>(std::ceil(style.size_px * 1.4 + 2 * pad)) + 2;
  if (style.box_opacity > 0.0) {
    overlay.box = DrawMask(mx, my, mw, mh, [&](cairo_t* cr) {
      const double r = pad, x1 = 0.5, y1 = 0.5, x2 = mw - 1.5, y2 = mh - 1.5;
      Cairo().cairo_new_sub_path(cr);
      Cairo().cairo_arc(cr, x2 - r, y1 + r, r, -M_PI / 2, 0);
      Cairo().cairo_arc(cr, x2 - r, y2 - r, r, 0, M_PI / 2);
      Cairo().cairo_arc(cr, x1 + r, y2 - r, r, M_PI / 2, M_PI);
      Cairo().cairo_arc(cr, x1 + r, y1 + r, r, M_PI, 1.5 * M_PI);
      Cairo().cairo_close_path(cr);
      Cairo().cairo_fill(cr);
    });
  }
  overlay.glyphs = DrawMask(mx, my, mw, mh, [&](cairo_t* cr) {
    SelectFont(cr, style);
    Cairo().cairo_move_to(cr, left - mx, y - my);
    Cairo().cairo_show_text(cr, text.c_str());
  });
  return overlay;
}

void Blend(const TextOverlay& text, Image* image) {
  if (text.style.box_opacity > 0.0) Blend(text.box, text.style.box, text.style.box_opacity, image);
  Blend(text.glyphs, text.style.color, 1.0, image);
}

void DrawText(Image* image, double x, double y, const std::string& text, const TextStyle& style) {
  Blend(MakeText(x, y, text, style), image);
}

}  // namespace headmotion::render
