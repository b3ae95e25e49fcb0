#include "headmotion/core/system_library.h"

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>

namespace headmotion::internal {
namespace {

std::string LoaderReason() {
  const char* reason = dlerror();
  return reason ? reason : "no reason given";
}

}  // namespace

Result<SystemLibrary> SystemLibrary::Open(const char* soname, const char* package) {
  // RTLD_LOCAL: the library's symbols resolve only through this handle, never in place of
  // another library's (or a host program's own copy of the same library).
  void* handle = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    return MakeError(ErrorCode::kNotFound, std::string("cannot load ") + soname +
                                               " (install the Debian package " + package +
                                               "): " + LoaderReason());
  }
  return SystemLibrary(handle, soname, package);
}

Result<void*> SystemLibrary::Symbol(const char* name) const {
  dlerror();  // Clears an earlier error, so that a null result is told from a failure.
  void* address = dlsym(handle_, name);
  if (!address) {
    return MakeError(ErrorCode::kNotFound, soname_ + " has no function " + name +
                                               " (install a newer Debian package " + package_ +
                                               "): " + LoaderReason());
  }
  return address;
}

void ExitWithLoaderError(const Status& status) {
  std::fprintf(stderr, "headmotion: %s\n", status.error().ToString().c_str());
  std::abort();
}

}  // namespace headmotion::internal
