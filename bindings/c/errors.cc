// Versions, statuses and the per-thread error of the C API.
#include <cstdlib>
#include <string>

#include "c_api.h"

namespace headmotion::capi {
namespace {

struct ThreadError {
  hm_status code = HM_OK;
  std::string message;
  // Used when the message could not be stored (no memory left for it).
  const char* fallback = nullptr;
};

thread_local ThreadError t_error;

}  // namespace

hm_status ToStatus(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return HM_ERROR_INVALID_ARGUMENT;
    case ErrorCode::kNotFound:
      return HM_ERROR_NOT_FOUND;
    case ErrorCode::kIo:
      return HM_ERROR_IO;
    case ErrorCode::kFormat:
      return HM_ERROR_FORMAT;
    case ErrorCode::kUnsupported:
      return HM_ERROR_UNSUPPORTED;
    case ErrorCode::kCorrupt:
      return HM_ERROR_CORRUPT;
    case ErrorCode::kData:
      return HM_ERROR_DATA;
    case ErrorCode::kInternal:
      return HM_ERROR_INTERNAL;
  }
  return HM_ERROR_INTERNAL;
}

void ClearError() noexcept {
  t_error.code = HM_OK;
  t_error.message.clear();  // Keeps its capacity: no allocation, no throw.
  t_error.fallback = nullptr;
}

hm_status SetError(hm_status code, std::string_view message, std::string_view detail) noexcept {
  t_error.code = code;
  try {
    t_error.message.assign(message);
    t_error.message.append(detail);
    t_error.fallback = nullptr;
  } catch (...) {
    t_error.message.clear();
    t_error.fallback = "out of memory while reporting an error";
  }
  return code;
}

hm_status SetError(const Error& error) noexcept {
  try {
    return SetError(ToStatus(error.code), error.ToString());
  } catch (...) {  // ToString could not allocate.
    return SetError(ToStatus(error.code), error.message);
  }
}

}  // namespace headmotion::capi

using headmotion::capi::t_error;

extern "C" {

const char* hm_version(void) { return HEADMOTION_VERSION; }
int hm_version_major(void) { return HEADMOTION_VERSION_MAJOR; }
int hm_version_minor(void) { return HEADMOTION_VERSION_MINOR; }
int hm_version_patch(void) { return HEADMOTION_VERSION_PATCH; }
int hm_abi_version(void) { return HM_ABI_VERSION; }

const char* hm_last_error(void) {
  return t_error.fallback != nullptr ? t_error.fallback : t_error.message.c_str();
}

hm_status hm_last_error_code(void) { return t_error.code; }

const char* hm_status_name(hm_status status) {
  switch (status) {
    case HM_OK:
      return "ok";
    case HM_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case HM_ERROR_NOT_FOUND:
      return "not found";
    case HM_ERROR_IO:
      return "io";
    case HM_ERROR_FORMAT:
      return "format";
    case HM_ERROR_UNSUPPORTED:
      return "unsupported";
    case HM_ERROR_CORRUPT:
      return "corrupt";
    case HM_ERROR_DATA:
      return "data";
    case HM_ERROR_INTERNAL:
      return "internal";
    case HM_ERROR_OUT_OF_MEMORY:
      return "out of memory";
  }
  return "unknown";
}

void hm_free(void* memory) { std::free(memory); }

}  // extern "C"
