#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/render/pitch_plot.h"
#include "render/cairo_library.h"
#include "render/overlay.h"
#include "render/plot_kit.h"

namespace headmotion::render {
namespace {

using prosody::CleanPitch;
using prosody::Phrase;
using prosody::Segment;
using prosody::Segmentation;

using Rgb = PlotColor;
constexpr Rgb kGrid{0.88, 0.88, 0.90};
constexpr Rgb kRaw{0.15, 0.30, 0.65};
constexpr Rgb kRemoved{0.90, 0.45, 0.05};
constexpr Rgb kDroppedInk{0.60, 0.60, 0.60};
constexpr Rgb kClean{0.10, 0.25, 0.60};
constexpr Rgb kFilled{0.05, 0.60, 0.25};
constexpr Rgb kVoicedShade[2] = {{0.86, 0.91, 0.98}, {0.78, 0.86, 0.97}};
constexpr Rgb kTailShade{0.94, 0.94, 0.94};
constexpr Rgb kOnset{0.45, 0.45, 0.50};
constexpr Rgb kPhrase{0.75, 0.10, 0.15};

// 1, 2 or 5 times a power of ten, near `span / target` ticks.
double NiceStep(double span, double target) {
  double raw = span / target;
  double p = std::pow(10.0, std::floor(std::log10(raw)));
  double m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

std::string Label(double value, double step) {
  int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  // "-0" reads oddly on an axis that crosses zero.
  if (std::string(buffer).find_first_not_of("-0.") == std::string::npos) {
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, 0.0);
  }
  return buffer;
}

// Axis limits around [lo, hi] rounded outward to ticks, unless the options fix them.
std::pair<double, double> AxisLimits(double lo, double hi, const PitchPlotOptions& options) {
  if (options.f0_min_hz > 0.0 && options.f0_max_hz > options.f0_min_hz) {
    return {options.f0_min_hz, options.f0_max_hz};
  }
  double step = NiceStep(std::max(hi - lo, 1.0), 6.0);
  double fmin = std::max(0.0, std::floor(lo / step) * step);
  double fmax = std::ceil(hi / step) * step;
  if (!(fmax > fmin)) fmax = fmin + step;
  return {fmin, fmax};
}

void Draw(cairo_t* cr, const pitch::PitchTrack& track, const Segmentation& seg, int width,
          int height, const PitchPlotOptions& options) {
  const CleanPitch& clean = seg.pitch();
  const int64_t n = clean.size();
  const double half_step = 0.5 * clean.grid().step_s;
  double t0 = 0.0, t1 = std::max(track.duration_s, n > 0 ? clean.time_s(n - 1) + half_step : 0.0);
  if (!(t1 > t0)) t1 = 1.0;

  // The raw panel shows every raw frame (octave errors included); the cleaned panel only
  // the plausible range, so that the kept contour is not squashed by the errors.
  double raw_lo = clean.range().floor_hz, raw_hi = clean.range().ceiling_hz;
  for (const pitch::PitchFrame& f : track.frames) {
    if (f.f0_hz > 0.0) {
      raw_lo = std::min(raw_lo, f.f0_hz);
      raw_hi = std::max(raw_hi, f.f0_hz);
    }
  }
  auto [raw_min, raw_max] = AxisLimits(raw_lo, raw_hi, options);
  auto [low_min, low_max] = AxisLimits(clean.range().floor_hz, clean.range().ceiling_hz, options);

  SetPlotColor(cr, {1, 1, 1});
  Cairo().cairo_paint(cr);
  const double left = 80, right = 24, top = 58, gap = 78, bottom = 58;
  const double ph = (height - top - gap - bottom) / 2.0;
  PlotArea raw{left, top, width - left - right, ph, t0, t1, raw_min, raw_max};
  PlotArea low{left, top + ph + gap, width - left - right, ph, t0, t1, low_min, low_max};

  SetPlotColor(cr, kPlotInk);
  DrawPlotText(cr, width / 2.0, 26,
               options.title.empty() ? std::string("Pitch and segments") : options.title, 0.5, 16,
               true);

  DrawSegmentedPitchPanel(cr, seg, low, "Cleaned and segmented", true);
  DrawPlotAxes(cr, raw, "Raw pitch (tracker output)", "F0 (Hz)", false);

  // Raw panel: plausible range, then the frames.
  Cairo().cairo_save(cr);
  Cairo().cairo_rectangle(cr, raw.x, raw.y, raw.width, raw.height);
  Cairo().cairo_clip(cr);
  SetPlotColor(cr, kRemoved);
  Cairo().cairo_set_line_width(cr, 1.0);
  const double dash[] = {6.0, 4.0};
  Cairo().cairo_set_dash(cr, dash, 2, 0);
  for (double hz : {clean.range().floor_hz, clean.range().ceiling_hz}) {
    Cairo().cairo_move_to(cr, raw.x, raw.Y(hz));
    Cairo().cairo_line_to(cr, raw.x + raw.width, raw.Y(hz));
  }
  Cairo().cairo_stroke(cr);
  Cairo().cairo_set_dash(cr, nullptr, 0, 0);
  for (int64_t i = 0; i < n; ++i) {
    double f = track.frames[static_cast<size_t>(i)].f0_hz;
    if (!(f > 0.0)) continue;
    bool removed = (clean.flags(i) & (prosody::kOutOfRange | prosody::kOctaveOutlier)) != 0;
    bool dropped = (clean.flags(i) & prosody::kDropped) != 0;
    SetPlotColor(cr, removed ? kRemoved : dropped ? kDroppedInk : kRaw);
    Cairo().cairo_arc(cr, raw.X(clean.time_s(i)), raw.Y(f), removed ? 2.4 : 1.8, 0, 2 * M_PI);
    Cairo().cairo_fill(cr);
  }
  Cairo().cairo_restore(cr);
  double legend = raw.x + raw.width;
  DrawLegendItem(cr, &legend, raw.y - 8, "plausible range", kRemoved, LegendSwatch::kDashedLine);
  DrawLegendItem(cr, &legend, raw.y - 8, "removed: blip", kDroppedInk, LegendSwatch::kDot);
  DrawLegendItem(cr, &legend, raw.y - 8, "removed: range / octave", kRemoved, LegendSwatch::kDot);
  DrawLegendItem(cr, &legend, raw.y - 8, "voiced frame", kRaw, LegendSwatch::kDot);
}

}  // namespace

void SetPlotColor(cairo_t* cr, const PlotColor& c) {
  Cairo().cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

Result<ImageFormat> ImageFormatFromPath(const std::string& path) {
  std::string lower = ToLower(path);
  if (EndsWith(lower, ".png")) return ImageFormat::kPng;
  if (EndsWith(lower, ".svg")) return ImageFormat::kSvg;
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   "unsupported figure format (the name must end in .png or .svg)");
}

void DrawPlotText(cairo_t* cr, double x, double y, const std::string& s, double align, double size,
                  bool bold) {
  Cairo().cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                                 bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  Cairo().cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  Cairo().cairo_text_extents(cr, s.c_str(), &e);
  Cairo().cairo_move_to(cr, x - align * e.x_advance, y);
  Cairo().cairo_show_text(cr, s.c_str());
}

void DrawPlotAxes(cairo_t* cr, const PlotArea& p, const std::string& title,
                  const std::string& value_label, bool time_label) {
  double tstep = NiceStep(p.t1_s - p.t0_s, std::max(4.0, p.width / 90.0));
  double fstep = NiceStep(p.v1 - p.v0, std::max(3.0, p.height / 45.0));
  Cairo().cairo_set_line_width(cr, 1.0);
  SetPlotColor(cr, kGrid);
  for (double t = std::ceil(p.t0_s / tstep) * tstep; t <= p.t1_s + 1e-9; t += tstep) {
    Cairo().cairo_move_to(cr, p.X(t), p.y);
    Cairo().cairo_line_to(cr, p.X(t), p.y + p.height);
  }
  for (double f = std::ceil(p.v0 / fstep) * fstep; f <= p.v1 + 1e-9; f += fstep) {
    Cairo().cairo_move_to(cr, p.x, p.Y(f));
    Cairo().cairo_line_to(cr, p.x + p.width, p.Y(f));
  }
  Cairo().cairo_stroke(cr);
  SetPlotColor(cr, kPlotInk);
  Cairo().cairo_rectangle(cr, p.x, p.y, p.width, p.height);
  Cairo().cairo_stroke(cr);
  for (double t = std::ceil(p.t0_s / tstep) * tstep; t <= p.t1_s + 1e-9; t += tstep) {
    Cairo().cairo_move_to(cr, p.X(t), p.y + p.height);
    Cairo().cairo_line_to(cr, p.X(t), p.y + p.height + 5);
    Cairo().cairo_stroke(cr);
    DrawPlotText(cr, p.X(t), p.y + p.height + 19, Label(t, tstep), 0.5, 12);
  }
  for (double f = std::ceil(p.v0 / fstep) * fstep; f <= p.v1 + 1e-9; f += fstep) {
    Cairo().cairo_move_to(cr, p.x - 5, p.Y(f));
    Cairo().cairo_line_to(cr, p.x, p.Y(f));
    Cairo().cairo_stroke(cr);
    DrawPlotText(cr, p.x - 8, p.Y(f) + 4, Label(f, fstep), 1.0, 12);
  }
  DrawPlotText(cr, p.x, p.y - 8, title, 0.0, 14, true);
  if (time_label) DrawPlotText(cr, p.x + p.width / 2, p.y + p.height + 38, "Time (s)", 0.5, 13);
  Cairo().cairo_save(cr);
  Cairo().cairo_translate(cr, p.x - 50, p.y + p.height / 2);
  Cairo().cairo_rotate(cr, -M_PI / 2);
  DrawPlotText(cr, 0, 0, value_label, 0.5, 13);
  Cairo().cairo_restore(cr);
}

void DrawLegendItem(cairo_t* cr, double* right, double y, const std::string& text,
                    const PlotColor& color, LegendSwatch swatch) {
  Cairo().cairo_set_font_size(cr, 12);
  Cairo().cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                                 CAIRO_FONT_WEIGHT_NORMAL);
  cairo_text_extents_t e;
  Cairo().cairo_text_extents(cr, text.c_str(), &e);
  double x = *right - e.x_advance;
  SetPlotColor(cr, kPlotInk);
  Cairo().cairo_move_to(cr, x, y);
  Cairo().cairo_show_text(cr, text.c_str());
  double sx = x - 22;
  SetPlotColor(cr, color);
  if (swatch == LegendSwatch::kDot) {
    Cairo().cairo_arc(cr, sx + 8, y - 4, 2.5, 0, 2 * M_PI);
    Cairo().cairo_fill(cr);
  } else if (swatch == LegendSwatch::kLine || swatch == LegendSwatch::kDashedLine) {
    Cairo().cairo_set_line_width(cr, 2.0);
    if (swatch == LegendSwatch::kDashedLine) {
      const double dash[] = {4.0, 3.0};
      Cairo().cairo_set_dash(cr, dash, 2, 0);
    }
    Cairo().cairo_move_to(cr, sx, y - 4);
    Cairo().cairo_line_to(cr, sx + 16, y - 4);
    Cairo().cairo_stroke(cr);
    Cairo().cairo_set_dash(cr, nullptr, 0, 0);
  } else {
    Cairo().cairo_rectangle(cr, sx, y - 10, 16, 10);
    Cairo().cairo_fill(cr);
  }
  *right = sx - 16;
}

void DrawSegmentedPitchPanel(cairo_t* cr, const Segmentation& seg, PlotArea low,
                             const std::string& title, bool time_label) {
  const CleanPitch& clean = seg.pitch();
  const int64_t n = clean.size();
  const double half_step = 0.5 * clean.grid().step_s;
  if (low.v0 == 0.0 && low.v1 == 0.0) {
    std::tie(low.v0, low.v1) = AxisLimits(clean.range().floor_hz, clean.range().ceiling_hz, {});
  }
  // Segment shading below the grid lines' ink.
  Cairo().cairo_save(cr);
  Cairo().cairo_rectangle(cr, low.x, low.y, low.width, low.height);
  Cairo().cairo_clip(cr);
  for (size_t s = 0; s < seg.segments().size(); ++s) {
    const Segment& g = seg.segments()[s];
    double xb = low.X(clean.time_s(g.begin) - half_step);
    double xv = low.X(clean.time_s(g.voiced_end) - half_step);
    double xe = low.X(clean.time_s(g.end) - half_step);
    SetPlotColor(cr, kVoicedShade[s % 2]);
    Cairo().cairo_rectangle(cr, xb, low.y, xv - xb, low.height);
    Cairo().cairo_fill(cr);
    SetPlotColor(cr, kTailShade);
    Cairo().cairo_rectangle(cr, xv, low.y, xe - xv, low.height);
    Cairo().cairo_fill(cr);
  }
  Cairo().cairo_restore(cr);

  DrawPlotAxes(cr, low, title, "F0 (Hz)", time_label);
  char summary[96];
  std::snprintf(summary, sizeof summary, "%zu segments in %zu phrases", seg.segments().size(),
                seg.phrases().size());
  SetPlotColor(cr, kPlotInk);
  DrawPlotText(cr, low.x + low.width, low.y + low.height + 38, summary, 1.0, 12);

  // Onsets, phrase boundaries, the contour.
  Cairo().cairo_save(cr);
  Cairo().cairo_rectangle(cr, low.x, low.y, low.width, low.height);
  Cairo().cairo_clip(cr);
  Cairo().cairo_set_line_width(cr, 1.0);
  SetPlotColor(cr, kOnset);
  for (const Segment& g : seg.segments()) {
    double x = std::round(low.X(clean.time_s(g.begin) - half_step)) + 0.5;
    Cairo().cairo_move_to(cr, x, low.y);
    Cairo().cairo_line_to(cr, x, low.y + low.height);
  }
  Cairo().cairo_stroke(cr);
  for (int pass = 0; pass < 2; ++pass) {
    bool filled = pass == 1;
    SetPlotColor(cr, filled ? kFilled : kClean);
    Cairo().cairo_set_line_width(cr, filled ? 2.6 : 2.0);
    Cairo().cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    Cairo().cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    // Each stroke joins consecutive voiced frames of one kind; a filled stretch includes its
    // two measured neighbours so that it visibly bridges the gap.
    for (int64_t i = 0; i + 1 < n; ++i) {
      if (!clean.voiced(i) || !clean.voiced(i + 1)) continue;
      bool is_filled = ((clean.flags(i) | clean.flags(i + 1)) & prosody::kInterpolated) != 0;
      if (is_filled != filled) continue;
      Cairo().cairo_move_to(cr, low.X(clean.time_s(i)), low.Y(clean.f0_hz(i)));
      Cairo().cairo_line_to(cr, low.X(clean.time_s(i + 1)), low.Y(clean.f0_hz(i + 1)));
    }
    Cairo().cairo_stroke(cr);
  }
  // Single-frame pitch segments (possible with min_voiced_s of one frame) as dots.
  SetPlotColor(cr, kClean);
  for (const Segment& g : seg.segments()) {
    if (g.voiced_length() == 1) {
      Cairo().cairo_arc(cr, low.X(clean.time_s(g.begin)), low.Y(clean.f0_hz(g.begin)), 2.0, 0,
                        2 * M_PI);
      Cairo().cairo_fill(cr);
    }
  }
  SetPlotColor(cr, kPhrase);
  Cairo().cairo_set_line_width(cr, 2.5);
  for (const Phrase& p : seg.phrases()) {
    for (int64_t frame : {p.begin, p.end}) {
      double x = low.X(clean.time_s(frame) - half_step);
      Cairo().cairo_move_to(cr, x, low.y);
      Cairo().cairo_line_to(cr, x, low.y + low.height);
    }
  }
  Cairo().cairo_stroke(cr);
  Cairo().cairo_restore(cr);
  double legend = low.x + low.width;
  DrawLegendItem(cr, &legend, low.y - 8, "phrase boundary", kPhrase, LegendSwatch::kLine);
  DrawLegendItem(cr, &legend, low.y - 8, "voiceless tail", kTailShade, LegendSwatch::kBox);
  DrawLegendItem(cr, &legend, low.y - 8, "pitch segment", kVoicedShade[1], LegendSwatch::kBox);
  DrawLegendItem(cr, &legend, low.y - 8, "interpolated", kFilled, LegendSwatch::kLine);
  DrawLegendItem(cr, &legend, low.y - 8, "cleaned F0", kClean, LegendSwatch::kLine);
}

Result<std::string> RenderFigure(ImageFormat format, int width, int height,
                                 const std::function<void(cairo_t*)>& draw) {
  if (Status cairo = LoadCairo(); !cairo) return cairo.error();
  auto in_range = [](int v) { return v >= 200 && v <= 20000; };
  if (!in_range(width) || !in_range(height)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "figure: width and height must be 200 - 20000 px");
  }
  std::string bytes;
  cairo_surface_t* surface =
      format == ImageFormat::kPng
          ? Cairo().cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)
          : Cairo().cairo_svg_surface_create_for_stream(AppendCairoBytes, &bytes, width, height);
  std::unique_ptr<cairo_surface_t, void (*)(cairo_surface_t*)> owner(surface,
                                                                     Cairo().cairo_surface_destroy);
  if (Cairo().cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    return MakeError(ErrorCode::kInternal,
                     std::string("figure: cairo: ") +
                         Cairo().cairo_status_to_string(Cairo().cairo_surface_status(surface)));
  }
  cairo_t* cr = Cairo().cairo_create(surface);
  draw(cr);
  cairo_status_t status = Cairo().cairo_status(cr);
  Cairo().cairo_destroy(cr);
  if (status == CAIRO_STATUS_SUCCESS && format == ImageFormat::kPng) {
    status = Cairo().cairo_surface_write_to_png_stream(surface, AppendCairoBytes, &bytes);
  }
  Cairo().cairo_surface_finish(surface);  // Flushes the SVG stream.
  if (status == CAIRO_STATUS_SUCCESS) status = Cairo().cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    return MakeError(ErrorCode::kInternal,
                     std::string("figure: cairo: ") + Cairo().cairo_status_to_string(status));
  }
  return bytes;
}

Result<std::string> RenderPitchFigure(const pitch::PitchTrack& track,
                                      const Segmentation& segmentation, ImageFormat format,
                                      const PitchPlotOptions& options) {
  if (Status cairo = LoadCairo(); !cairo) return cairo.error();
  if (static_cast<int64_t>(track.frames.size()) != segmentation.pitch().size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "figure: the segmentation does not belong to this pitch track");
  }
  int width = options.width_px;
  if (width == 0) {
    width = static_cast<int>(std::clamp(40.0 * track.duration_s + 104.0, 900.0, 3200.0));
  }
  return RenderFigure(format, width, options.height_px, [&](cairo_t* cr) {
    Draw(cr, track, segmentation, width, options.height_px, options);
  });
}

Status WritePitchFigure(const pitch::PitchTrack& track, const Segmentation& segmentation,
                        const std::string& path, const PitchPlotOptions& options) {
  auto format = ImageFormatFromPath(path);
  if (!format) return format.error();
  auto bytes = RenderPitchFigure(track, segmentation, *format, options);
  if (!bytes) return bytes.error();
  return WriteFileAtomic(path, *bytes, /*binary=*/true);
}

}  // namespace headmotion::render
