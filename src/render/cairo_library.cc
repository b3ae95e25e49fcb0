#include "render/cairo_library.h"

#include "headmotion/core/system_library.h"

namespace headmotion::render {
namespace {

const headmotion::internal::LoadedLibrary<CairoLibrary>& Library() {
  static const auto loaded = headmotion::internal::OpenLibrary<CairoLibrary>(
      HEADMOTION_CAIRO_SONAME, HEADMOTION_CAIRO_PACKAGE,
      [](const headmotion::internal::SystemLibrary& library, CairoLibrary& table) -> Status {
#define HEADMOTION_CAIRO_BIND(name) HEADMOTION_BIND_FUNCTION(library, table, name)
        HEADMOTION_CAIRO_FUNCTIONS(HEADMOTION_CAIRO_BIND)
#undef HEADMOTION_CAIRO_BIND
        return Status();
      });
  return loaded;
}

}  // namespace

Status LoadCairo() { return Library().status; }

const CairoLibrary& Cairo() { return headmotion::internal::FunctionsOrExit(Library()); }

}  // namespace headmotion::render
