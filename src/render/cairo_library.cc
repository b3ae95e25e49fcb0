#include "render/cairo_library.h"

#include <cstdio>
#include <cstdlib>

#include "headmotion/core/system_library.h"

namespace headmotion::render {
namespace {

struct Loaded {
  CairoLibrary functions;
  Status status;
};

Loaded Load() {
  Loaded out;
  Result<headmotion::internal::SystemLibrary> library =
      headmotion::internal::SystemLibrary::Open(HEADMOTION_CAIRO_SONAME, HEADMOTION_CAIRO_PACKAGE);
  if (!library) {
    out.status = library.error();
    return out;
  }
#define HEADMOTION_CAIRO_BIND(name)                                                    \
  if (Status bound = library->Bind(#name, out.functions.name); !bound && out.status) { \
    out.status = bound;                                                                \
  }
  HEADMOTION_CAIRO_FUNCTIONS(HEADMOTION_CAIRO_BIND)
#undef HEADMOTION_CAIRO_BIND
  return out;
}

const Loaded& Library() {
  static const Loaded loaded = Load();
  return loaded;
}

}  // namespace

Status LoadCairo() { return Library().status; }

const CairoLibrary& Cairo() {
  const Loaded& loaded = Library();
  if (!loaded.status) {
    std::fprintf(stderr, "headmotion: %s\n", loaded.status.error().ToString().c_str());
    std::abort();
  }
  return loaded.functions;
}

}  // namespace headmotion::render
