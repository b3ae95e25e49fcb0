#include "headmotion/render/motion_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "headmotion/core/atomic_file.h"
#include "render/cairo_library.h"
#include "render/plot_kit.h"

namespace headmotion::render {
namespace {

constexpr std::array<PlotColor, 3> kSeries = {{{0.10, 0.35, 0.75},    // yaw / x
                                               {0.85, 0.33, 0.10},    // pitch / y
                                               {0.10, 0.58, 0.30}}};  // roll / z
constexpr PlotColor kOnsetLine{0.55, 0.55, 0.60};
constexpr PlotColor kZero{0.45, 0.45, 0.50};

// Three series sampled at the track's frames; NaN where the track has no sample.
struct Series {
  std::array<std::vector<double>, 3> values;
  double lo = 0.0, hi = 0.0;
};

// Yaw and roll are unwrapped so that a turn through +-180 degrees stays one curve.
Series Angles(const motion::HeadTrack& track) {
  Series s;
  const double nan = std::nan("");
  std::array<double, 3> previous = {nan, nan, nan};
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) {
      for (auto& v : s.values) v.push_back(nan);
      continue;
    }
    motion::YawPitchRoll a = motion::ToYawPitchRoll(track.rotations[static_cast<size_t>(i)]);
    std::array<double, 3> deg = {a.yaw * 180.0 / M_PI, a.pitch * 180.0 / M_PI,
                                 a.roll * 180.0 / M_PI};
    for (int k : {0, 2}) {
      if (std::isfinite(previous[k])) {
        deg[k] += 360.0 * std::round((previous[k] - deg[k]) / 360.0);
      }
    }
    for (int k = 0; k < 3; ++k) {
      s.values[k].push_back(deg[k]);
      previous[k] = deg[k];
    }
  }
  return s;
}

// Centimetres relative to the mean of the valid frames.
Series Translation(const motion::HeadTrack& track) {
  Series s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int64_t count = 0;
  for (int64_t i = 0; i < track.size(); ++i) {
    if (!track.is_valid(i)) continue;
    mean += track.translations_m[static_cast<size_t>(i)];
    ++count;
  }
  if (count > 0) mean /= static_cast<double>(count);
  for (int64_t i = 0; i < track.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      s.values[k].push_back(track.is_valid(i)
                                ? (track.translations_m[static_cast<size_t>(i)][k] - mean[k]) * 100
                                : std::nan(""));
    }
  }
  return s;
}

// Value limits rounded outward to a step of 1, 2 or 5 times a power of ten, spanning at least
// `min_span` so that a still head does not magnify noise.
void Limits(Series* s, double min_span) {
  double lo = 1e300, hi = -1e300;
  for (const auto& v : s->values) {
    for (double x : v) {
      if (!std::isfinite(x)) continue;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  if (lo > hi) lo = hi = 0.0;
  const double mid = 0.5 * (lo + hi);
  lo = std::min(lo, mid - 0.5 * min_span);
  hi = std::max(hi, mid + 0.5 * min_span);
  const double raw = (hi - lo) / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  const double step = (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
  s->lo = std::floor(lo / step) * step;
  s->hi = std::ceil(hi / step) * step;
}

void Onsets(cairo_t* cr, const PlotArea& area, const prosody::Segmentation* seg) {
  if (seg == nullptr) return;
  const prosody::CleanPitch& clean = seg->pitch();
  const double half_step = 0.5 * clean.grid().step_s;
  SetPlotColor(cr, kOnsetLine);
  Cairo().cairo_set_line_width(cr, 1.0);
  const double dash[] = {3.0, 3.0};
  Cairo().cairo_set_dash(cr, dash, 2, 0);
  for (const prosody::Segment& g : seg->segments()) {
    const double x = std::round(area.X(clean.time_s(g.begin) - half_step)) + 0.5;
    Cairo().cairo_move_to(cr, x, area.y);
    Cairo().cairo_line_to(cr, x, area.y + area.height);
  }
  Cairo().cairo_stroke(cr);
  Cairo().cairo_set_dash(cr, nullptr, 0, 0);
}

void SeriesPanel(cairo_t* cr, const motion::HeadTrack& track, const Series& s, PlotArea area,
                 const std::string& title, const std::string& value_label,
                 const std::array<const char*, 3>& names, const prosody::Segmentation* seg,
                 bool time_label) {
  area.v0 = s.lo;
  area.v1 = s.hi;
  DrawPlotAxes(cr, area, title, value_label, time_label);
  Cairo().cairo_save(cr);
  Cairo().cairo_rectangle(cr, area.x, area.y, area.width, area.height);
  Cairo().cairo_clip(cr);
  Onsets(cr, area, seg);
  if (area.v0 < 0.0 && area.v1 > 0.0) {
    SetPlotColor(cr, kZero);
    Cairo().cairo_set_line_width(cr, 1.0);
    Cairo().cairo_move_to(cr, area.x, std::round(area.Y(0.0)) + 0.5);
    Cairo().cairo_line_to(cr, area.x + area.width, std::round(area.Y(0.0)) + 0.5);
    Cairo().cairo_stroke(cr);
  }
  Cairo().cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  Cairo().cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int k = 0; k < 3; ++k) {
    SetPlotColor(cr, kSeries[k]);
    Cairo().cairo_set_line_width(cr, 1.8);
    const std::vector<double>& v = s.values[k];
    bool drawing = false;
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        drawing = false;
        continue;
      }
      const double x = area.X(track.time_s(static_cast<int64_t>(i)));
      const double y = area.Y(v[i]);
      if (drawing) {
        Cairo().cairo_line_to(cr, x, y);
      } else {
        Cairo().cairo_move_to(cr, x, y);
        // A lone sample between gaps still shows as a dot.
        Cairo().cairo_line_to(cr, x, y);
      }
      drawing = true;
    }
    Cairo().cairo_stroke(cr);
  }
  Cairo().cairo_restore(cr);
  double legend = area.x + area.width;
  if (seg != nullptr) {
    DrawLegendItem(cr, &legend, area.y - 8, "segment onset", kOnsetLine, LegendSwatch::kDashedLine);
  }
  for (int k = 2; k >= 0; --k) {
    DrawLegendItem(cr, &legend, area.y - 8, names[k], kSeries[k], LegendSwatch::kLine);
  }
}

}  // namespace

Result<std::string> RenderMotionFigure(const motion::HeadTrack& track,
                                       const prosody::Segmentation* seg, ImageFormat format,
                                       const MotionPlotOptions& options) {
  if (Status cairo = LoadCairo(); !cairo) return cairo.error();
  HM_RETURN_IF_ERROR(motion::Validate(track));
  const bool translation = options.show_translation && track.has_translation();
  const int panels = 1 + (translation ? 1 : 0) + (seg != nullptr ? 1 : 0);
  double t0 = std::min(0.0, track.start_time_s);
  double t1 = track.start_time_s + track.duration_s();
  if (seg != nullptr && seg->pitch().size() > 0) {
    const prosody::CleanPitch& clean = seg->pitch();
    t1 = std::max(t1, clean.time_s(clean.size() - 1) + 0.5 * clean.grid().step_s);
  }
  if (!(t1 > t0)) t1 = t0 + 1.0;
  int width = options.width_px;
  if (width == 0) width = static_cast<int>(std::clamp(40.0 * (t1 - t0) + 104.0, 900.0, 3200.0));
  const double top = 58, gap = 78, bottom = 58, left = 80, right = 24;
  int height = options.height_px;
  if (height == 0) height = static_cast<int>(top + bottom + gap * (panels - 1) + 260.0 * panels);

  Series angles = Angles(track);
  Limits(&angles, 10.0);
  Series moves;
  if (translation) {
    moves = Translation(track);
    Limits(&moves, 2.0);
  }
  return RenderFigure(format, width, height, [&](cairo_t* cr) {
    Cairo().cairo_set_source_rgb(cr, 1, 1, 1);
    Cairo().cairo_paint(cr);
    const double ph = (height - top - bottom - gap * (panels - 1)) / panels;
    SetPlotColor(cr, kPlotInk);
    DrawPlotText(cr, width / 2.0, 26,
                 options.title.empty() ? std::string("Head motion") : options.title, 0.5, 16, true);
    PlotArea area{left, top, width - left - right, ph, t0, t1, 0, 1};
    int drawn = 0;
    SeriesPanel(cr, track, angles, area, "Head rotation", "Angle (\u00b0)",
                {"yaw (+ left)", "pitch (+ down)", "roll (+ right ear down)"}, seg,
                ++drawn == panels);
    if (translation) {
      area.y += ph + gap;
      SeriesPanel(cr, track, moves, area, "Head translation from its mean", "Offset (cm)",
                  {"x (+ left)", "y (+ up)", "z (+ forward)"}, seg, ++drawn == panels);
    }
    if (seg != nullptr) {
      area.y += ph + gap;
      area.v0 = area.v1 = 0.0;
      DrawSegmentedPitchPanel(cr, *seg, area, "Speech pitch and segments", true);
    }
  });
}

Status WriteMotionFigure(const motion::HeadTrack& track, const prosody::Segmentation* seg,
                         const std::string& path, const MotionPlotOptions& options) {
  Result<ImageFormat> format = ImageFormatFromPath(path);
  if (!format) return format.error();
  Result<std::string> bytes = RenderMotionFigure(track, seg, *format, options);
  if (!bytes) return bytes.error();
  return WriteFileAtomic(path, *bytes, /*binary=*/true);
}

}  // namespace headmotion::render
