#include "headmotion/core/result.h"

#include <cstdio>
#include <cstdlib>

#include "headmotion/core/text.h"

namespace headmotion {

const char* ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kNotFound:
      return "not found";
    case ErrorCode::kIo:
      return "i/o";
    case ErrorCode::kFormat:
      return "format";
    case ErrorCode::kUnsupported:
      return "unsupported";
    case ErrorCode::kCorrupt:
      return "corrupt";
    case ErrorCode::kData:
      return "data";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "unknown";
}

std::string Error::ToString() const {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!location.empty()) out += location + ": ";
  out += message;
  // Names and values quoted from input may hold control characters: one line, always.
  return EscapeForTerminal(out);
}

Error Error::InFile(const std::string& path) const {
  Error e = *this;
  if (e.file.empty()) e.file = path;
  return e;
}

Error MakeError(ErrorCode code, std::string message) {
  return Error{code, {}, {}, std::move(message)};
}

Error MakeError(ErrorCode code, std::string file, std::string location, std::string message) {
  return Error{code, std::move(file), std::move(location), std::move(message)};
}

void AssertFailed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "headmotion: internal assertion failed: %s (%s:%d)\n", expr, file, line);
  std::abort();
}

}  // namespace headmotion
