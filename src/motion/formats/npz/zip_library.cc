#include "motion/formats/npz/zip_library.h"

#include "headmotion/core/system_library.h"

namespace headmotion::motion {
namespace {

HEADMOTION_DEFINE_LIBRARY_LOADER(Library, ZipLibrary, HEADMOTION_LIBZIP_SONAME,
                                 HEADMOTION_LIBZIP_PACKAGE, HEADMOTION_ZIP_FUNCTIONS)

}  // namespace

Status LoadZip() { return Library().status; }

const ZipLibrary& Zip() { return headmotion::internal::FunctionsOrExit(Library()); }

}  // namespace headmotion::motion
