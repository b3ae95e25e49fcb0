// Shared libraries of the system opened when a command first needs them, not at start-up.
//
// A few of the CLI's libraries serve one or two commands each but bring large trees of their
// own: matio (MATLAB files) brings HDF5 and with it curl, GnuTLS, Kerberos and LDAP; cairo
// (figures and text) brings X11 and fontconfig; PortAudio (the microphone) brings JACK and
// ALSA; libzip (NumPy .npz archives) brings OpenSSL's libcrypto; libsoxr (resampling) brings
// the OpenMP runtime. Linked normally, the dynamic loader maps and relocates all of them before
// main() of every command, about 20 ms of CPU each time. They are opened with dlopen instead, by
// the code that uses them, and their functions are looked up into a table of pointers
// (HEADMOTION_DEFINE_LIBRARY_LOADER below). A library that is missing or too old is then one
// error of the command that needs it, naming the package to install, rather than a program
// that does not start at all.
//
// Opened libraries stay loaded until the process ends (closing them is not safe while
// their threads or caches may live on).
#pragma once

#include <cstring>
#include <string>

#include "headmotion/core/result.h"

namespace headmotion::internal {

class SystemLibrary {
 public:
  // dlopen(soname); `package` names what to install when it fails. The error:
  // "cannot load libcairo.so.2 (install the Debian package libcairo2): <dlerror's reason>".
  static Result<SystemLibrary> Open(const char* soname, const char* package);

  // The address of the function `name` in `slot`, whose type the caller declares (the
  // library's own prototype, decltype(&name)). An error names the library and the function.
  template <typename Function>
  Status Bind(const char* name, Function*& slot) const {
    Result<void*> address = Symbol(name);
    if (!address) return address.error();
    static_assert(sizeof(slot) == sizeof(void*));
    std::memcpy(&slot, &*address, sizeof(slot));  // POSIX: data and function pointers agree.
    return Status();
  }

  const std::string& soname() const { return soname_; }

 private:
  SystemLibrary(void* handle, std::string soname, std::string package)
      : handle_(handle), soname_(std::move(soname)), package_(std::move(package)) {}
  Result<void*> Symbol(const char* name) const;

  void* handle_ = nullptr;
  std::string soname_;
  std::string package_;
};

// A table of one library's functions and the outcome of opening it: what OpenLibrary gives.
template <typename Table>
struct LoadedLibrary {
  Table functions;
  Status status;
};

// Opens `soname` and binds the table's functions with bind_all(library, table), a Status.
// Meant for a function-local static (HEADMOTION_DEFINE_LIBRARY_LOADER below), so that the
// library is opened once per process, by the first call.
template <typename Table, typename BindAll>
LoadedLibrary<Table> OpenLibrary(const char* soname, const char* package, BindAll&& bind_all) {
  LoadedLibrary<Table> out;
  Result<SystemLibrary> library = SystemLibrary::Open(soname, package);
  if (!library) {
    out.status = library.error();
    return out;
  }
  out.status = bind_all(*library, out.functions);
  return out;
}

// Prints "headmotion: <the error>" to stderr and aborts.
[[noreturn]] void ExitWithLoaderError(const Status& status);

// The functions of a table that must be open: a caller that skipped its stage's Load*()
// (a programming error) gets them loaded here, or the process ends with the loader's message.
template <typename Table>
const Table& FunctionsOrExit(const LoadedLibrary<Table>& loaded) {
  if (!loaded.status) ExitWithLoaderError(loaded.status);
  return loaded.functions;
}

}  // namespace headmotion::internal

// A table of a library's functions from an X-macro list of their names (FUNCTIONS(X) calls
// X(name) for each): each slot under the function's own name, with its own prototype.
//
//   #define MY_ZIP_FUNCTIONS(X) X(zip_open) X(zip_close)
//   struct ZipTable { MY_ZIP_FUNCTIONS(HEADMOTION_FUNCTION_SLOT) };
//   HEADMOTION_DEFINE_LIBRARY_LOADER(ZipLoaded, ZipTable, "libzip.so.4", "libzip4",
//                                    MY_ZIP_FUNCTIONS)
//
// defines `const LoadedLibrary<ZipTable>& ZipLoaded()`, which opens the library and binds
// every slot on its first call (a missing function is its status' error).
#define HEADMOTION_FUNCTION_SLOT(name) decltype(&::name) name = nullptr;

#define HEADMOTION_DEFINE_LIBRARY_LOADER(loader, Table, soname, package, FUNCTIONS) \
  const ::headmotion::internal::LoadedLibrary<Table>& loader() {                    \
    static const auto loaded = ::headmotion::internal::OpenLibrary<Table>(          \
        soname, package,                                                            \
        [](const ::headmotion::internal::SystemLibrary& library,                    \
           Table& table) -> ::headmotion::Status {                                  \
          FUNCTIONS(HEADMOTION_BIND_TABLE_SLOT)                                     \
          return ::headmotion::Status();                                            \
        });                                                                         \
    return loaded;                                                                  \
  }
// One slot in HEADMOTION_DEFINE_LIBRARY_LOADER's binding (the names `library` and `table` are
// its lambda's): a missing function returns the error.
#define HEADMOTION_BIND_TABLE_SLOT(name) \
  if (::headmotion::Status bound = library.Bind(#name, table.name); !bound) return bound;
