// cairo, opened when a figure, a frame or a text is first drawn (core/system_library.h says
// why not at start-up). The drawing code calls cairo through Cairo(): Cairo().cairo_move_to(cr,
// x, y) is cairo_move_to(cr, x, y).
#pragma once

#include <cairo-svg.h>
#include <cairo.h>

#include "headmotion/core/result.h"
#include "headmotion/core/system_library.h"

// The functions the project calls, each under its own name and with its own prototype.
#define HEADMOTION_CAIRO_FUNCTIONS(X)                                                              \
  X(cairo_arc)                                                                                     \
  X(cairo_clip)                                                                                    \
  X(cairo_close_path) X(cairo_create) X(cairo_destroy) X(cairo_fill) X(cairo_image_surface_create) \
      X(cairo_image_surface_get_data) X(cairo_image_surface_get_stride) X(cairo_line_to)           \
          X(cairo_move_to) X(cairo_new_sub_path) X(cairo_paint) X(cairo_rectangle)                 \
              X(cairo_restore) X(cairo_rotate) X(cairo_save) X(cairo_select_font_face)             \
                  X(cairo_set_dash) X(cairo_set_font_size) X(cairo_set_line_cap)                   \
                      X(cairo_set_line_join) X(cairo_set_line_width) X(cairo_set_source_rgb)       \
                          X(cairo_set_source_rgba) X(cairo_show_text) X(cairo_status)              \
                              X(cairo_status_to_string) X(cairo_stroke) X(cairo_surface_destroy)   \
                                  X(cairo_surface_finish) X(cairo_surface_flush)                   \
                                      X(cairo_surface_mark_dirty) X(cairo_surface_status)          \
                                          X(cairo_surface_write_to_png_stream)                     \
                                              X(cairo_svg_surface_create_for_stream)               \
                                                  X(cairo_text_extents) X(cairo_translate)

namespace headmotion::render {

struct CairoLibrary {
  HEADMOTION_CAIRO_FUNCTIONS(HEADMOTION_FUNCTION_SLOT)
};

// Opens cairo once per process (later calls give the first call's outcome). Every entry
// point of the stage that draws calls it first and returns its error.
Status LoadCairo();

// The functions, after a successful LoadCairo(). Called before (a missing LoadCairo() in an
// entry point) it loads cairo itself, and ends the process with the loader's message if that
// fails.
const CairoLibrary& Cairo();

}  // namespace headmotion::render
