#include "motion/formats/npz/zip_library.h"

#include "headmotion/core/system_library.h"

namespace headmotion::motion {
namespace {

const headmotion::internal::LoadedLibrary<ZipLibrary>& Library() {
  static const auto loaded = headmotion::internal::OpenLibrary<ZipLibrary>(
      HEADMOTION_LIBZIP_SONAME, HEADMOTION_LIBZIP_PACKAGE,
      [](const headmotion::internal::SystemLibrary& library, ZipLibrary& table) -> Status {
#define HEADMOTION_ZIP_BIND(name) HEADMOTION_BIND_FUNCTION(library, table, name)
        HEADMOTION_ZIP_FUNCTIONS(HEADMOTION_ZIP_BIND)
#undef HEADMOTION_ZIP_BIND
        return Status();
      });
  return loaded;
}

}  // namespace

Status LoadZip() { return Library().status; }

const ZipLibrary& Zip() { return headmotion::internal::FunctionsOrExit(Library()); }

}  // namespace headmotion::motion
