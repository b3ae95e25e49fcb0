// The C API's internals: the structs behind its opaque handles, the per-thread error, the
// guard every exported function runs its body in, and the reading of versioned parameter
// structs. Internal to libheadmotion_c; the public header is include/headmotion/c/headmotion.h.
#pragma once

#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "embed.h"
#include "headmotion/c/headmotion.h"
#include "headmotion/core/result.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/synthesis/stream.h"

struct hm_database {
  headmotion::bindings::DatabasePtr db;
};

struct hm_motion {
  headmotion::bindings::Motion motion;
  bool synthesized = false;
};

struct hm_pitch {
  headmotion::pitch::PitchTrack track;
  std::string source;  // The audio file, recorded in the JSON format; empty for samples.
  std::vector<double> times_s, f0_hz, strength, intensity_db;
};

struct hm_stream {
  std::unique_ptr<headmotion::bindings::Stream> stream;
  std::vector<headmotion::synthesis::StreamPose> pending;  // Final, not pulled from [next].
  size_t next = 0;
};

namespace headmotion::capi {

hm_status ToStatus(ErrorCode code);

// The calling thread's error (hm_last_error). None of these throw.
void ClearError() noexcept;
// The message is `message` followed by `detail`.
hm_status SetError(hm_status code, std::string_view message, std::string_view detail = {}) noexcept;
hm_status SetError(const Error& error) noexcept;
inline hm_status Invalid(std::string_view message) noexcept {
  return SetError(HM_ERROR_INVALID_ARGUMENT, message);
}

// Runs the body of an exported function: clears the thread's error, and turns every exception
// into a status and a message, so that none crosses the C interface.
template <typename Body>
hm_status Guard(Body&& body) noexcept {
  ClearError();
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return SetError(HM_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return SetError(HM_ERROR_INTERNAL, "internal error: ", e.what());
  } catch (...) {
    return SetError(HM_ERROR_INTERNAL, "internal error: an unknown exception");
  }
}

// Copies a caller's parameter struct over the defaults. `user` may be NULL (the defaults); its
// struct_size must cover at least the fields of the first version of the struct (`min_size`)
// and at most the fields this library knows (sizeof(T)).
template <typename T>
hm_status ReadParams(const T* user, const T& defaults, size_t min_size, const char* type, T& out) {
  out = defaults;
  if (user == nullptr) return HM_OK;
  if (user->struct_size < min_size || user->struct_size > sizeof(T)) {
    return SetError(
        user->struct_size > sizeof(T) ? HM_ERROR_UNSUPPORTED : HM_ERROR_INVALID_ARGUMENT,
        std::string(type) + ".struct_size is " + std::to_string(user->struct_size) +
            "; this library reads " + std::to_string(min_size) + " to " +
            std::to_string(sizeof(T)) + " bytes (initialise it with " + type +
            "_init or _default)");
  }
  std::memcpy(static_cast<void*>(&out), static_cast<const void*>(user), user->struct_size);
  out.struct_size = sizeof(T);
  return HM_OK;
}

// The body of every hm_*_init: the caller's struct zeroed, the defaults it has room for.
template <typename T>
hm_status InitParams(T* user, size_t struct_size, const T& defaults, size_t min_size,
                     const char* type) {
  if (user == nullptr) return Invalid(std::string(type) + " is NULL");
  if (struct_size < min_size) {
    return Invalid(std::string(type) + " of " + std::to_string(struct_size) +
                   " bytes is smaller than any version of it (" + std::to_string(min_size) + ")");
  }
  std::memset(static_cast<void*>(user), 0, struct_size);
  std::memcpy(static_cast<void*>(user), static_cast<const void*>(&defaults),
              struct_size < sizeof(T) ? struct_size : sizeof(T));
  user->struct_size = struct_size;
  if (struct_size > sizeof(T)) {
    return SetError(HM_ERROR_UNSUPPORTED, std::string(type) + " of " + std::to_string(struct_size) +
                                              " bytes is newer than this library (" +
                                              std::to_string(sizeof(T)) + ")");
  }
  return HM_OK;
}

// A copy of `text` in memory the caller frees with hm_free.
hm_status CopyOut(const std::string& text, char** out);

// A C string argument that may be NULL (then `fallback`).
inline std::string OrDefault(const char* text, const std::string& fallback) {
  return text != nullptr ? std::string(text) : fallback;
}

// An array's first element for an accessor, NULL for an empty array.
inline const double* DataOrNull(const std::vector<double>& v) {
  return v.empty() ? nullptr : v.data();
}

// The parameter structs' defaults and their conversion to the library's parameters.
hm_synthesis_params DefaultSynthesisParams();
hm_status ToSynthesisParams(const hm_synthesis_params* user, synthesis::SynthesisParams& out);

}  // namespace headmotion::capi
