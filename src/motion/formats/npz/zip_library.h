// libzip, opened when the first NumPy .npz archive is read or written (core/system_library.h
// says why not at start-up: libzip brings OpenSSL's libcrypto). The archive code calls libzip
// through Zip(): Zip().zip_close(archive) is zip_close(archive).
#pragma once

#include <zip.h>

#include "headmotion/core/result.h"
#include "headmotion/core/system_library.h"

// The functions the project calls, each under its own name and with its own prototype.
// clang-format off
#define HEADMOTION_ZIP_FUNCTIONS(X)                                                   \
  X(zip_close) X(zip_discard) X(zip_error_fini) X(zip_error_init) X(zip_error_strerror) \
  X(zip_fclose) X(zip_file_add) X(zip_file_strerror) X(zip_fopen_index) X(zip_fread)    \
  X(zip_get_error) X(zip_get_name) X(zip_get_num_entries) X(zip_name_locate)            \
  X(zip_open_from_source) X(zip_set_file_compression) X(zip_source_buffer)              \
  X(zip_source_buffer_create) X(zip_source_close) X(zip_source_free) X(zip_source_keep) \
  X(zip_source_open) X(zip_source_read) X(zip_source_stat) X(zip_stat_index)            \
  X(zip_stat_init)
// clang-format on

namespace headmotion::motion {

struct ZipLibrary {
  HEADMOTION_ZIP_FUNCTIONS(HEADMOTION_FUNCTION_SLOT)
};

// Opens libzip once per process (later calls give the first call's outcome). Every entry
// point of the archive code calls it first and returns its error.
Status LoadZip();

// The functions, after a successful LoadZip() (core/system_library.h, FunctionsOrExit).
const ZipLibrary& Zip();

}  // namespace headmotion::motion
