#include "headmotion/core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

namespace headmotion {
namespace fs = std::filesystem;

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
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return MakeError(ErrorCode::kInvalidArgument, path, "", "is a directory, not a file");
  }
  fs::path target(path);
  fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kIo, path, "",
                     "cannot write: folder " + dir.string() + " does not exist");
  }
  std::random_device rd;
  temp_path_ = (dir / ("." + target.filename().string() + ".tmp" + std::to_string(getpid()) + "-" +
                       std::to_string(rd() % 1000000)))
                   .string();
  file_.open(temp_path_,
             std::ios::out | std::ios::trunc | (binary ? std::ios::binary : std::ios::openmode{}));
  if (!file_) {
    std::string reason = std::strerror(errno);
    temp_path_.clear();
    return MakeError(ErrorCode::kIo, path, "", "cannot write: " + reason);
  }
  return Status::Ok();
}

Status CheckWritable(const std::string& path) {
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
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    return MakeError(ErrorCode::kIo, path_, "",
                     std::string("cannot rename into place: ") + std::strerror(errno));
  }
  committed_ = true;
  return Status::Ok();
}

Status WriteFileAtomic(const std::string& path, std::string_view contents, bool binary) {
  AtomicFile out;
  HM_RETURN_IF_ERROR(out.Open(path, binary));
  out.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  return out.Commit();
}

Result<std::string> ReadFileBytes(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return MakeError(ErrorCode::kInvalidArgument, path, "", "is a directory, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!fs::exists(path, ec)) return MakeError(ErrorCode::kNotFound, path, "", "no such file");
    return MakeError(ErrorCode::kIo, path, "", std::string("cannot read: ") + std::strerror(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return MakeError(ErrorCode::kIo, path, "", "read failed");
  return ss.str();
}

}  // namespace headmotion
