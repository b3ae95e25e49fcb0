// headmotion render, internal: the figure kit behind every figure of the library (the pitch
// figure, the motion figure, the evaluation report's figures): axes with ticks and labels,
// text, legend entries, the segmented pitch panel, and a cairo surface rendered to PNG or SVG
// bytes. Used only inside src/ (render and evaluation), so that no public header exposes
// cairo.
#pragma once

#include <functional>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/render/figure.h"

// cairo's drawing context, declared as cairo.h does (the blocks below draw with it).
typedef struct _cairo cairo_t;

namespace headmotion::render {

// Building blocks of the figure, for figures of other stages drawn in the same style.
struct PlotColor {
  double r = 0, g = 0, b = 0;  // 0 - 1
};
// The figures' text, frame and tick colour.
inline constexpr PlotColor kPlotInk{0.12, 0.12, 0.14};
void SetPlotColor(cairo_t* cr, const PlotColor& color);

// A panel's plot area in device units (px; SVG points), with its time and value axes.
struct PlotArea {
  double x = 0, y = 0, width = 0, height = 0;
  double t0_s = 0, t1_s = 1;
  double v0 = 0, v1 = 1;  // Value axis, bottom to top.
  double X(double t) const { return x + (t - t0_s) / (t1_s - t0_s) * width; }
  double Y(double v) const { return y + height - (v - v0) / (v1 - v0) * height; }
};

// Grid, frame, ticks and tick labels, the title above the area, the value axis label at its
// left and, when `time_label`, "Time (s)" below it.
void DrawPlotAxes(cairo_t* cr, const PlotArea& area, const std::string& title,
                  const std::string& value_label, bool time_label);

// One line of text at (x, y) (baseline); align 0 = left end, 0.5 = centre, 1 = right end.
void DrawPlotText(cairo_t* cr, double x, double y, const std::string& text, double align,
                  double size, bool bold = false);

enum class LegendSwatch { kDot, kLine, kDashedLine, kBox };

// A legend entry whose text ends at *right; moves *right to the left of the entry.
void DrawLegendItem(cairo_t* cr, double* right, double y, const std::string& text,
                    const PlotColor& color, LegendSwatch swatch);

// The figure's lower panel: the cleaned contour with its segments shaded, onsets and phrase
// boundaries, axes, title and legend, in `area` (its t0_s, t1_s are used; v0 = v1 = 0 puts the
// plausible range, rounded outward, on the F0 axis).
void DrawSegmentedPitchPanel(cairo_t* cr, const prosody::Segmentation& segmentation, PlotArea area,
                             const std::string& title, bool time_label);

// A figure's bytes: `draw` paints a width x height surface (PNG or SVG). Fails when width or
// height is outside 200 - 20000 or cairo fails.
Result<std::string> RenderFigure(ImageFormat format, int width, int height,
                                 const std::function<void(cairo_t*)>& draw);

}  // namespace headmotion::render
