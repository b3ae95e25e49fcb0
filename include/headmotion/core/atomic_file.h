// headmotion core: atomic file output.
//
// Output files are written to a temporary file beside the target and renamed over it only
// when complete, so a failed run never leaves a half-written file:
//
//   AtomicFile out;
//   HM_RETURN_IF_ERROR(out.Open(path));
//   out.stream() << ...;
//   HM_RETURN_IF_ERROR(out.Commit());   // without Commit() the temporary is removed
//
// The path "-" means standard output (written directly, no rename).
#pragma once

#include <fstream>
#include <ostream>
#include <string>
#include <string_view>

#include "headmotion/core/result.h"

namespace headmotion {

class AtomicFile {
 public:
  AtomicFile() = default;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // Removes the temporary file if Commit() did not succeed.

  // Creates the temporary file; fails if the target's folder is missing or unwritable,
  // or if the target is a directory.
  Status Open(const std::string& path, bool binary = false);
  std::ostream& stream();
  // Flushes, closes and renames the temporary file onto the target.
  Status Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream file_;
  bool to_stdout_ = false;
  bool committed_ = false;
};

// Fails as AtomicFile::Open(path) would (folder missing or unwritable, target a directory)
// without leaving anything behind, so that a command can refuse an unwritable output before
// its work rather than after it. "-" (standard output) always passes.
Status CheckWritable(const std::string& path);

// Writes `contents` to `path` atomically.
Status WriteFileAtomic(const std::string& path, std::string_view contents, bool binary = false);

// Reads a whole file (binary). Readers parse from memory so that the file size bounds every
// offset and allocation. Fails on a missing file ("no such file"), a directory ("is a
// directory") or a read error, naming the file.
Result<std::string> ReadFileBytes(const std::string& path);

}  // namespace headmotion
