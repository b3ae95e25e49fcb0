#include "render/cairo_library.h"

#include "headmotion/core/system_library.h"

namespace headmotion::render {
namespace {

HEADMOTION_DEFINE_LIBRARY_LOADER(Library, CairoLibrary, HEADMOTION_CAIRO_SONAME,
                                 HEADMOTION_CAIRO_PACKAGE, HEADMOTION_CAIRO_FUNCTIONS)

}  // namespace

Status LoadCairo() { return Library().status; }

const CairoLibrary& Cairo() { return headmotion::internal::FunctionsOrExit(Library()); }

}  // namespace headmotion::render
