#include "headmotion/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "headmotion/core/text.h"

namespace headmotion {
namespace fs = std::filesystem;

namespace {

enum class TargetKind { kNew, kRegular, kDirect };

struct Target {
  std::string path;  // Symlinks followed.
  TargetKind kind = TargetKind::kNew;
  struct stat existing {};
};

// Where a write to `path` lands and whether it may: the checks shared by Open and
// CheckWritable.
Result<Target> Examine(const std::string& path) {
  Result<std::string> resolved = ResolveWriteTarget(path);
  if (!resolved) return resolved.error();
  Target t;
  t.path = *resolved;
  if (stat(t.path.c_str(), &t.existing) == 0) {
    const mode_t mode = t.existing.st_mode;
    if (S_ISDIR(mode)) {
      return MakeError(ErrorCode::kInvalidArgument, path, "", "is a directory, not a file");
    }
    if (S_ISCHR(mode) || S_ISFIFO(mode)) {
      t.kind = TargetKind::kDirect;
      return t;
    }
    if (!S_ISREG(mode)) {
      return MakeError(ErrorCode::kInvalidArgument, path, "",
                       std::string("is a ") + (S_ISBLK(mode) ? "block device" : "socket") +
                           ", not a file; not written");
    }
    if ((mode & 0222) == 0 || access(t.path.c_str(), W_OK) != 0) {
      return MakeError(ErrorCode::kIo, path, "",
                       "is read-only (mode " + FormatOctalMode(mode & 07777) +
                           "); not replaced (make it writable or write to another file)");
    }
    t.kind = TargetKind::kRegular;
  } else if (errno == ELOOP) {
    return UnreadableError(path, ELOOP);
  }
  const fs::path target(t.path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kIo, path, "",
                     "cannot write: folder " + dir.string() + " does not exist");
  }
  return t;
}

}  // namespace

AtomicFile::~AtomicFile() {
  if (!to_stdout_ && !committed_ && !temp_path_.empty()) {
    if (file_.is_open()) file_.close();
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

Status AtomicFile::Open(const std::string& path, bool binary) {
  path_ = path;
  if (path == "-") {
    to_stdout_ = true;
    return Status::Ok();
  }
  Result<Target> target = Examine(path);
  if (!target) return target.error();
  target_path_ = target->path;
  const auto mode = std::ios::out | std::ios::trunc | (binary ? std::ios::binary : std::ios::openmode{});
  if (target->kind == TargetKind::kDirect) {
    file_.open(target_path_, mode);
    if (!file_) return MakeError(ErrorCode::kIo, path, "", std::string("cannot write: ") + std::strerror(errno));
    return Status::Ok();
  }
  RemoveStaleTemporaries(target_path_);
  temp_path_ = TemporaryPathBeside(target_path_);
  cleanup_.Register(temp_path_);
  file_.open(temp_path_, mode);
  if (!file_) {
    std::string reason = std::strerror(errno);
    cleanup_.Release();
    temp_path_.clear();
    return MakeError(ErrorCode::kIo, path, "", "cannot write: " + reason);
  }
  if (target->kind == TargetKind::kRegular) {
    // The replacement keeps the file's permissions and, where we may set it, its owner.
    chmod(temp_path_.c_str(), target->existing.st_mode & 07777);
    if (geteuid() == 0) {
      if (chown(temp_path_.c_str(), target->existing.st_uid, target->existing.st_gid) != 0) {
        // Not fatal: the file is still written, owned by root.
      }
    }
  }
  return Status::Ok();
}

Status CheckWritable(const std::string& path) {
  if (path == "-") return Status::Ok();
  Result<Target> target = Examine(path);
  if (!target) return target.error();
  if (target->kind == TargetKind::kDirect) return Status::Ok();
  AtomicFile probe;  // Its temporary file is removed when it goes out of scope.
  return probe.Open(path);
}

std::ostream& AtomicFile::stream() {
  if (to_stdout_) return std::cout;
  return file_;
}

Status AtomicFile::Commit() {
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) return MakeError(ErrorCode::kIo, "<stdout>", "", "write failed");
    committed_ = true;
    return Status::Ok();
  }
  file_.flush();
  bool good = static_cast<bool>(file_);
  file_.close();
  if (!good || file_.fail()) {
    return MakeError(ErrorCode::kIo, path_, "", "write failed (disk full?)");
  }
  if (temp_path_.empty()) {  // Written directly to a device or FIFO.
    committed_ = true;
    return Status::Ok();
  }
  if (std::rename(temp_path_.c_str(), target_path_.c_str()) != 0) {
    return MakeError(ErrorCode::kIo, path_, "",
                     std::string("cannot rename into place: ") + std::strerror(errno));
  }
  cleanup_.Release();
  committed_ = true;
  return Status::Ok();
}

ExternalOutput::~ExternalOutput() {
  if (!temp_path_.empty()) unlink(temp_path_.c_str());
}

Status ExternalOutput::Open(const std::string& path, const std::string& suffix) {
  path_ = path;
  Result<Target> target = Examine(path);
  if (!target) return target.error();
  target_path_ = target->path;
  direct_ = target->kind == TargetKind::kDirect;
  // A device or FIFO target gets its temporary file in the system's temporary folder.
  const std::string beside = direct_ ? (fs::temp_directory_path() / "headmotion-output").string()
                                     : target_path_;
  if (!direct_) RemoveStaleTemporaries(target_path_);
  std::string name = TemporaryPathBeside(beside, suffix);
  cleanup_.Register(name);
  const int fd = open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    cleanup_.Release();
    return MakeError(ErrorCode::kIo, path, "", std::string("cannot write: ") + std::strerror(errno));
  }
  if (target->kind == TargetKind::kRegular) fchmod(fd, target->existing.st_mode & 07777);
  close(fd);
  temp_path_ = std::move(name);
  return Status::Ok();
}

Status ExternalOutput::Commit() {
  if (direct_) {
    std::ifstream in(temp_path_, std::ios::binary);
    std::ofstream out(target_path_, std::ios::out | std::ios::binary);
    out << in.rdbuf();
    out.flush();
    if (!in || !out) return MakeError(ErrorCode::kIo, path_, "", "write failed");
  } else if (std::rename(temp_path_.c_str(), target_path_.c_str()) != 0) {
    return MakeError(ErrorCode::kIo, path_, "",
                     std::string("cannot rename into place: ") + std::strerror(errno));
  }
  if (direct_) unlink(temp_path_.c_str());
  cleanup_.Release();
  temp_path_.clear();
  return Status::Ok();
}

Status WriteFileAtomic(const std::string& path, std::string_view contents, bool binary) {
  AtomicFile out;
  HM_RETURN_IF_ERROR(out.Open(path, binary));
  out.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  return out.Commit();
}

Result<std::string> ReadFileBytes(const std::string& path, uint64_t limit) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return UnreadableError(path, errno);
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    close(fd);
    return UnreadableError(path, e);
  }
  if (S_ISDIR(st.st_mode)) {
    close(fd);
    return UnreadableError(path, EISDIR);
  }
  if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) > limit) {
    close(fd);
    return MakeError(ErrorCode::kData, path, "",
                     "is " + FormatByteSize(static_cast<uint64_t>(st.st_size)) +
                         ", over the limit of " + FormatByteSize(limit) + " for an input file");
  }
  std::string bytes;
  if (S_ISREG(st.st_mode)) bytes.reserve(static_cast<size_t>(st.st_size));
  Status status = ReadBounded(fd, path, limit, [&](const char* data, size_t size) {
    bytes.append(data, size);
    return Status::Ok();
  });
  close(fd);
  if (!status) return status.error();
  return bytes;
}

}  // namespace headmotion
