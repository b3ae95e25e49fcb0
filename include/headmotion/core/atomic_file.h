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
// The path "-" means standard output (written directly, no rename). What a target may be
// (docs/files.md):
// - a new or existing regular file: replaced atomically, keeping an existing file's mode
//   (and, for root, its owner); a file the user may not write, or one without any write
//   permission bit (mode 0444, even for root), is refused, never replaced;
// - a symlink: followed, and the file it names replaced atomically beside that file;
// - a character device or FIFO (/dev/null, /dev/stdout, a named pipe): written directly;
// - a directory, block device or socket: refused.
// The temporary file is removed on SIGINT / SIGTERM (core/file_safety.h).
#pragma once

#include <fstream>
#include <ostream>
#include <string>
#include <string_view>

#include "headmotion/core/file_safety.h"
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
  std::string path_;         // As given (errors name it).
  std::string target_path_;  // Where it lands: symlinks followed.
  std::string temp_path_;    // Empty when written directly (stdout, device, FIFO).
  std::ofstream file_;
  RemoveOnInterrupt cleanup_;
  bool to_stdout_ = false;
  bool committed_ = false;
};

// An output that another program writes (ffmpeg): a temporary file beside the target, removed
// on failure or interrupt, renamed over the target by Commit (copied into it when the target
// is a device or FIFO). The same checks as AtomicFile::Open.
class ExternalOutput {
 public:
  ExternalOutput() = default;
  ExternalOutput(const ExternalOutput&) = delete;
  ExternalOutput& operator=(const ExternalOutput&) = delete;
  ~ExternalOutput();

  // Creates the (empty) temporary file, whose name ends in `suffix` (".mp4").
  Status Open(const std::string& path, const std::string& suffix);
  const std::string& temp_path() const { return temp_path_; }
  Status Commit();

 private:
  std::string path_;
  std::string target_path_;
  std::string temp_path_;
  bool direct_ = false;
  RemoveOnInterrupt cleanup_;
};

// Fails as AtomicFile::Open(path) would (folder missing or unwritable, target a directory,
// read-only or a block device) without leaving anything behind and without opening a device
// or FIFO, so that a command can refuse an unwritable output before its work rather than
// after it. "-" (standard output) always passes.
Status CheckWritable(const std::string& path);

// Writes `contents` to `path` atomically.
Status WriteFileAtomic(const std::string& path, std::string_view contents, bool binary = false);

// Reads a whole file (binary). Readers parse from memory so that the file size bounds every
// offset and allocation. Fails on a missing file ("no such file"), a symlink loop, a
// directory ("is a directory"), a file over `limit` bytes (a pipe or device is read up to
// it, never without end) or a read error, naming the file.
Result<std::string> ReadFileBytes(const std::string& path, uint64_t limit = kMaxInputBytes);

}  // namespace headmotion
