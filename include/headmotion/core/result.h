// headmotion core: results that carry located error messages.
//
// Every operation that can fail on user input (a file, an argument, a corpus) returns a
// Result<T> or a Status. An Error names what failed (the file), where (line and column,
// byte offset, field) and why, so the CLI can print exactly one clear line:
//
//   Result<AudioBuffer> audio = audio::DecodeFile(path, options);
//   if (!audio) { std::cerr << audio.error().ToString() << "\n"; return 1; }
//   Use(*audio);
//
// Programmer errors (violated preconditions) use HM_ASSERT instead; file content never does.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace headmotion {

enum class ErrorCode {
  kInvalidArgument,  // A parameter or option outside its documented range.
  kNotFound,         // A file, joint, marker or column that does not exist.
  kIo,               // The operating system refused a read or a write.
  kFormat,           // The content does not follow its format (bad magic, syntax, sizes).
  kUnsupported,      // Valid content this version cannot handle (a newer format version).
  kCorrupt,          // A checksum or an internal consistency check failed.
  kData,             // Well-formed input whose values are unusable (NaN, too short, silent).
  kInternal,         // A library the project calls failed in an unexpected way.
};

// Name of an error code, e.g. "format".
const char* ErrorCodeName(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string file;      // The file concerned, empty when none.
  std::string location;  // "line 12, column 4", "byte 1024", "field poses"; empty when none.
  std::string message;   // What is wrong, in words a user understands.

  // "FILE: LOCATION: MESSAGE" with empty parts left out, on one line: control characters
  // quoted from the input are escaped ("\n", "\x1b"; core/text.h EscapeForTerminal).
  std::string ToString() const;

  // Returns a copy that names `path` if no file is named yet.
  Error InFile(const std::string& path) const;
};

Error MakeError(ErrorCode code, std::string message);
Error MakeError(ErrorCode code, std::string file, std::string location, std::string message);

// Success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design.
  static Status Ok() { return Status(); }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

// A value or an Error.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design.
  Result(Error error) : data_(std::move(error)) {}  // NOLINT: implicit by design.
  Result(Status status) : data_(status.error()) {}  // NOLINT: only from a failed Status.

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const Error& error() const { return std::get<Error>(data_); }
  Status status() const { return ok() ? Status() : Status(error()); }

  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> data_;
};

// Aborts with a message: for violated preconditions, never for bad input.
[[noreturn]] void AssertFailed(const char* expr, const char* file, int line);

}  // namespace headmotion

#define HM_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ::headmotion::AssertFailed(#expr, __FILE__, __LINE__))

// Returns the error of a failed Status or Result from the calling function.
#define HM_RETURN_IF_ERROR(expr)                \
  do {                                          \
    auto hm_status_ = (expr);                   \
    if (!hm_status_) return hm_status_.error(); \
  } while (false)
