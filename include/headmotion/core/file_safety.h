// headmotion core: the promises about the files a run reads and writes (docs/files.md).
//
// - An output is never the same file as an input or as another output of the same run
//   (compared by device and inode, so symlinks, hard links and "./" spellings are caught);
//   CheckDistinctFiles refuses such a run before any work.
// - Outputs go through AtomicFile (atomic_file.h): a temporary file beside the target renamed
//   over it, so a failed or interrupted run never leaves half a file. The temporaries are
//   registered here and removed on SIGINT / SIGTERM (InstallInterruptCleanup); one left by
//   SIGKILL is removed by the next run that writes the same target.
// - Inputs are bounded: ReadFileBytes (atomic_file.h) refuses files over kMaxInputBytes, and
//   reads pipes or devices up to the same limit, never without end.
//
//   int main() {
//     InstallInterruptCleanup();
//     HM_RETURN_IF_ERROR(CheckDistinctFiles({{"in.wav", "the audio", false},
//                                            {"out.bvh", "the motion (-o)", true}}));
//     ...
//   }
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion {

// The largest file a reader holds in memory (motion captures, manifests, text): far above the
// largest real capture (an hour of 120 fps full-body BVH is about 300 MB; the corpus takes are
// a few MB). Pipes and devices are read up to it, never without end.
inline constexpr uint64_t kMaxInputBytes = uint64_t{1} << 30;  // 1 GiB
// The most audio a pipe or device may deliver (bytes), spooled to a temporary file: three
// hours of 48 kHz 32-bit float stereo audio, with room to spare.
inline constexpr uint64_t kMaxAudioStreamBytes = uint64_t{16} << 30;  // 16 GiB

// Reads `fd` to its end in blocks, handing each to `sink`. Fails, naming `name`, on a read
// error, when more than `limit` bytes arrive ("a device or pipe without end?"), or with the
// first error `sink` returns. The one read loop of ReadFileBytes and ReadableInput.
Status ReadBounded(int fd, const std::string& name, uint64_t limit,
                   const std::function<Status(const char* data, size_t size)>& sink);

// One file a run reads or writes. `role` names it in errors ("the audio", "--explain").
struct FileUse {
  std::string path;
  std::string role;
  bool output = false;
};

// Fails, naming the file and both roles, when an output is the same file as an input or as
// another output. "-" (standard input or output) and character devices (/dev/null, a
// terminal) are exempt; an output that does not exist yet is compared by its resolved path.
Status CheckDistinctFiles(const std::vector<FileUse>& files);

// The path a write to `path` lands on: symlinks are followed (relative ones against their
// own folder) to the file they name, which need not exist yet. Fails on a symlink loop or a
// chain longer than 40 links.
Result<std::string> ResolveWriteTarget(const std::string& path);

// Why `path` cannot be opened for reading, from the errno of the failed open or stat:
// "no such file", "symlink loop", "permission denied", ... One line, naming the file.
Error UnreadableError(const std::string& path, int error_number);

// Removes `path` if the process gets SIGINT or SIGTERM while the object lives.
class RemoveOnInterrupt {
 public:
  RemoveOnInterrupt() = default;
  explicit RemoveOnInterrupt(const std::string& path) { Register(path); }
  RemoveOnInterrupt(const RemoveOnInterrupt&) = delete;
  RemoveOnInterrupt& operator=(const RemoveOnInterrupt&) = delete;
  ~RemoveOnInterrupt() { Release(); }
  void Register(const std::string& path);
  void Release();  // The path is no longer removed on a signal.

 private:
  int slot_ = -1;
};

// A child process killed (SIGKILL) before the temporaries are removed on SIGINT / SIGTERM, so
// that it cannot recreate them.
class KillOnInterrupt {
 public:
  explicit KillOnInterrupt(pid_t pid);
  KillOnInterrupt(const KillOnInterrupt&) = delete;
  KillOnInterrupt& operator=(const KillOnInterrupt&) = delete;
  ~KillOnInterrupt();

 private:
  int slot_ = -1;
};

// While one exists, SIGINT / SIGTERM are held back: the cleanup runs (and ends the process)
// when the last one goes. For the moment between starting a child and registering it
// (KillOnInterrupt), in which the cleanup could not kill it:
//
//   { DeferInterrupts hold;  posix_spawn(&pid, ...);  kill_on_interrupt.emplace(pid); }
class DeferInterrupts {
 public:
  DeferInterrupts();
  DeferInterrupts(const DeferInterrupts&) = delete;
  DeferInterrupts& operator=(const DeferInterrupts&) = delete;
  ~DeferInterrupts();
};

// Installs the SIGINT / SIGTERM handler that kills the registered children, removes the
// registered temporaries and then ends the process by the same signal. Idempotent.
void InstallInterruptCleanup();

// The name of a new temporary file beside `target` (same folder, so that a rename is
// atomic): ".<name>.headmotion-<pid>-<random><suffix>".
std::string TemporaryPathBeside(const std::string& target, const std::string& suffix = "");

// Removes temporaries beside `target` left by processes that no longer run (killed by
// SIGKILL or a power cut). Temporaries of running processes are left alone. Each folder is
// listed once per process (its hidden entries kept), so that writing many outputs into one
// folder does not read it once for each.
void RemoveStaleTemporaries(const std::string& target);

// An input argument that may be a pipe, a device or standard input ("-"), made readable as
// often as a reader needs (an audio file is probed, then decoded): a regular file is used as
// it is; anything else is copied, exactly once, to a temporary file in $TMPDIR (at most
// `limit` bytes), removed when the object goes or on SIGINT / SIGTERM. Never blocks on
// reopening a FIFO whose writer is gone.
class ReadableInput {
 public:
  static Result<ReadableInput> Open(const std::string& name, uint64_t limit);
  ReadableInput(ReadableInput&&) noexcept;
  ReadableInput& operator=(ReadableInput&&) noexcept;
  ~ReadableInput();

  const std::string& path() const { return path_; }  // The file to read.
  const std::string& name() const { return name_; }  // As the user gave it.
  bool spooled() const { return path_ != name_; }
  // An error about path() told as one about name().
  Error Attribute(Error error) const;

 private:
  ReadableInput() = default;
  std::string name_;
  std::string path_;
  std::unique_ptr<RemoveOnInterrupt> cleanup_;
};

}  // namespace headmotion
