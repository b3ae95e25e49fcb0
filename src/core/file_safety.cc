#include "headmotion/core/file_safety.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "headmotion/core/text.h"

namespace headmotion {
namespace fs = std::filesystem;

namespace {

// What identifies a file: device and inode when it exists, else its resolved path.
struct Identity {
  bool exempt = false;  // "-" or a character device: any number of uses.
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string resolved;
  bool operator==(const Identity& o) const {
    if (exists != o.exists) return false;
    return exists ? dev == o.dev && ino == o.ino : resolved == o.resolved;
  }
};

Identity Identify(const FileUse& use) {
  Identity id;
  if (use.path == "-") {
    id.exempt = true;
    return id;
  }
  struct stat st {};
  if (stat(use.path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.exempt = S_ISCHR(st.st_mode);
    return id;
  }
  Result<std::string> target = ResolveWriteTarget(use.path);
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(target ? *target : use.path, ec), ec);
  id.resolved = ec ? use.path : p.lexically_normal().string();
  return id;
}

// Registered temporaries and children, read by the signal handler: fixed slots, no
// allocation and no locks, so that the handler only reads memory that stays valid.
constexpr int kPathSlots = 64;
constexpr size_t kPathCapacity = 4096;
struct PathSlot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 registered.
  std::array<char, kPathCapacity> path{};
};
PathSlot g_paths[kPathSlots];
constexpr int kChildSlots = 16;
std::atomic<pid_t> g_children[kChildSlots];

// DeferInterrupts: how many are alive, and the signal that came meanwhile (0: none).
std::atomic<int> g_defer{0};
std::atomic<int> g_pending{0};

extern "C" void OnInterrupt(int signal_number) {
  if (g_defer.load() > 0) {
    g_pending.store(signal_number);
    return;
  }
  for (std::atomic<pid_t>& child : g_children) {
    const pid_t pid = child.load();
    if (pid > 0) {
      kill(pid, SIGKILL);
      // Reaped before the unlinks below: a child inside open(O_CREAT) finishes that call
      // before SIGKILL lands, and would otherwise recreate a temporary just removed.
      while (waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
  }
  for (PathSlot& slot : g_paths) {
    if (slot.state.load() == 2) unlink(slot.path.data());
  }
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  sigemptyset(&fallback.sa_mask);
  sigaction(signal_number, &fallback, nullptr);
  raise(signal_number);  // Delivered when the handler returns: the default action ends us.
}

std::string TemporaryPrefix(const std::string& name) { return "." + name + ".headmotion-"; }

// The pid a temporary's name carries after `prefix`, or -1.
long PidAfter(const std::string& name, size_t at) {
  long pid = 0;
  size_t i = at;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9' && i - at < 10) {
    pid = pid * 10 + (name[i] - '0');
    ++i;
  }
  if (i == at || i >= name.size() || name[i] != '-') return -1;
  return pid;
}

}  // namespace

Result<std::string> ResolveWriteTarget(const std::string& path) {
  fs::path p(path);
  for (int links = 0;; ++links) {
    struct stat st {};
    if (lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p.string();
    if (links == 40) return UnreadableError(path, ELOOP);
    std::error_code ec;
    fs::path next = fs::read_symlink(p, ec);
    if (ec) return MakeError(ErrorCode::kIo, path, "", "cannot read the symlink: " + ec.message());
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
}

Error UnreadableError(const std::string& path, int error_number) {
  switch (error_number) {
    case ENOENT:
      return MakeError(ErrorCode::kNotFound, path, "", "no such file");
    case ELOOP:
      return MakeError(ErrorCode::kIo, path, "", "too many levels of symbolic links (a loop)");
    case EACCES:
      return MakeError(ErrorCode::kIo, path, "", "permission denied");
    case ENOTDIR:
      return MakeError(ErrorCode::kNotFound, path, "", "a part of the path is not a folder");
    case EISDIR:
      return MakeError(ErrorCode::kInvalidArgument, path, "", "is a directory, not a file");
    case ENAMETOOLONG:
      return MakeError(ErrorCode::kInvalidArgument, path, "", "the name is too long");
    default:
      return MakeError(ErrorCode::kIo, path, "",
                       std::string("cannot read: ") + std::strerror(error_number));
  }
}

Status CheckDistinctFiles(const std::vector<FileUse>& files) {
  std::vector<Identity> ids;
  ids.reserve(files.size());
  for (const FileUse& f : files) ids.push_back(Identify(f));
  for (size_t i = 0; i < files.size(); ++i) {
    if (!files[i].output || ids[i].exempt) continue;
    for (size_t j = 0; j < files.size(); ++j) {
      if (j == i || ids[j].exempt || !(ids[i] == ids[j])) continue;
      if (files[j].output && j > i) continue;  // A pair of outputs is reported once.
      const std::string same =
          files[j].path == files[i].path ? std::string() : " (" + files[j].path + ")";
      if (files[j].output) {
        return MakeError(ErrorCode::kInvalidArgument, files[i].path, "",
                         files[i].role + " is the same file as " + files[j].role + same +
                             "; give each output its own file");
      }
      return MakeError(ErrorCode::kInvalidArgument, files[i].path, "",
                       files[i].role + " is the same file as " + files[j].role + same +
                           ", which would be overwritten; write to another file");
    }
  }
  return Status::Ok();
}

Status ReadBounded(int fd, const std::string& name, uint64_t limit,
                   const std::function<Status(const char* data, size_t size)>& sink) {
  char buffer[1 << 16];
  uint64_t total = 0;
  while (true) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      return MakeError(ErrorCode::kIo, name, "",
                       std::string("read failed: ") + std::strerror(errno));
    }
    if (n == 0) return Status::Ok();
    total += static_cast<uint64_t>(n);
    if (total > limit) {
      return MakeError(ErrorCode::kData, name, "",
                       "delivers more than the limit of " + FormatByteSize(limit) +
                           " for an input (a device or pipe without end?)");
    }
    HM_RETURN_IF_ERROR(sink(buffer, static_cast<size_t>(n)));
  }
}

Result<ReadableInput> ReadableInput::Open(const std::string& name, uint64_t limit) {
  ReadableInput input;
  input.name_ = name;
  input.path_ = name;
  const std::string source = name == "-" ? "/dev/stdin" : name;
  struct stat st {};
  if (stat(source.c_str(), &st) != 0) return UnreadableError(name, errno);
  if (S_ISDIR(st.st_mode)) return UnreadableError(name, EISDIR);
  if (S_ISREG(st.st_mode) && name != "-") return input;
  const int in = name == "-" ? dup(STDIN_FILENO) : open(source.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) return UnreadableError(name, errno);
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec);
  const std::string spool =
      TemporaryPathBeside(((ec ? fs::path("/tmp") : dir) / "headmotion-input").string());
  input.cleanup_ = std::make_unique<RemoveOnInterrupt>(spool);
  const int out = open(spool.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (out < 0) {
    const int e = errno;
    close(in);
    return MakeError(ErrorCode::kIo, name, "",
                     "cannot copy the stream to " + spool + ": " + std::strerror(e));
  }
  input.path_ = spool;
  Status status = ReadBounded(in, name, limit, [&](const char* data, size_t size) -> Status {
    for (size_t done = 0; done < size;) {
      const ssize_t w = write(out, data + done, size - done);
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) {
        return MakeError(ErrorCode::kIo, name, "",
                         "cannot copy the stream to " + spool + ": " + std::strerror(errno));
      }
      done += static_cast<size_t>(w);
    }
    return Status::Ok();
  });
  close(in);
  if (close(out) != 0 && status) {
    status = MakeError(ErrorCode::kIo, name, "", "cannot copy the stream to " + spool);
  }
  if (!status) {
    unlink(spool.c_str());
    return status.error();
  }
  return input;
}

ReadableInput::ReadableInput(ReadableInput&&) noexcept = default;
ReadableInput& ReadableInput::operator=(ReadableInput&&) noexcept = default;
ReadableInput::~ReadableInput() {
  if (cleanup_ && spooled()) unlink(path_.c_str());
}

Error ReadableInput::Attribute(Error error) const {
  if (!spooled()) return error;
  if (error.file == path_ || error.file.empty()) error.file = name_;
  for (size_t at; (at = error.message.find(path_)) != std::string::npos;) {
    error.message.replace(at, path_.size(), name_);
  }
  return error;
}

void RemoveOnInterrupt::Register(const std::string& path) {
  Release();
  if (path.size() >= kPathCapacity) return;  // Removed by the next run instead.
  for (int i = 0; i < kPathSlots; ++i) {
    int expected = 0;
    if (g_paths[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_paths[i].path.data(), path.c_str(), path.size() + 1);
      g_paths[i].state.store(2);
      slot_ = i;
      return;
    }
  }
}

void RemoveOnInterrupt::Release() {
  if (slot_ >= 0) g_paths[slot_].state.store(0);
  slot_ = -1;
}

KillOnInterrupt::KillOnInterrupt(pid_t pid) {
  for (int i = 0; i < kChildSlots; ++i) {
    pid_t expected = 0;
    if (g_children[i].compare_exchange_strong(expected, pid)) {
      slot_ = i;
      return;
    }
  }
}

KillOnInterrupt::~KillOnInterrupt() {
  if (slot_ >= 0) g_children[slot_].store(0);
}

DeferInterrupts::DeferInterrupts() { g_defer.fetch_add(1); }

DeferInterrupts::~DeferInterrupts() {
  if (g_defer.fetch_sub(1) == 1) {
    const int pending = g_pending.exchange(0);
    if (pending != 0) OnInterrupt(pending);
  }
}

void InstallInterruptCleanup() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  for (int s : {SIGINT, SIGTERM}) {
    struct sigaction previous {};
    sigaction(s, nullptr, &previous);
    if (previous.sa_handler == SIG_IGN) continue;  // nohup and friends: keep ignoring.
    sigaction(s, &action, nullptr);
  }
}

std::string TemporaryPathBeside(const std::string& target, const std::string& suffix) {
  static std::atomic<unsigned> counter{0};
  thread_local std::mt19937 random{std::random_device{}()};
  const fs::path t(target);
  const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const auto tag = static_cast<unsigned>(random() % 1000000u) * 64u + (counter++ % 64u);
  return (dir / (TemporaryPrefix(t.filename().string()) + std::to_string(getpid()) + "-" +
                 std::to_string(tag) + suffix))
      .string();
}

namespace {

// The hidden entries (names starting with '.') of each folder written to, listed once per
// process: a batch writing thousands of outputs into one folder would otherwise read the
// whole folder for each of them (2.5 ms for 9000 entries). Temporaries left by processes that
// died are what is looked for; those that die while this one runs are left to the next.
class HiddenEntries {
 public:
  // Calls `visit(name)` for each hidden entry of `dir`; an entry it returns true for (removed)
  // is forgotten.
  template <typename Visit>
  void ForEach(const fs::path& dir, Visit&& visit) {
    std::error_code ec;
    fs::path key = fs::absolute(dir, ec).lexically_normal();
    if (ec) key = dir;
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = folders_.find(key.string());
    if (it == folders_.end()) it = folders_.emplace(key.string(), List(dir)).first;
    std::vector<std::string>& names = it->second;
    names.erase(std::remove_if(names.begin(), names.end(), visit), names.end());
  }

 private:
  static std::vector<std::string> List(const fs::path& dir) {
    std::vector<std::string> names;
    DIR* d = opendir(dir.c_str());
    if (!d) return names;
    while (const dirent* e = readdir(d)) {
      if (e->d_name[0] == '.' && std::strcmp(e->d_name, ".") != 0 &&
          std::strcmp(e->d_name, "..") != 0) {
        names.emplace_back(e->d_name);
      }
    }
    closedir(d);
    return names;
  }

  std::mutex mutex_;
  std::unordered_map<std::string, std::vector<std::string>> folders_;
};

HiddenEntries& Hidden() {
  static HiddenEntries entries;
  return entries;
}

}  // namespace

void RemoveStaleTemporaries(const std::string& target) {
  const fs::path t(target);
  const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const std::string name = t.filename().string();
  // Today's names, and the ".<name>.tmp<pid>-<n>" of earlier versions.
  const std::string prefixes[] = {TemporaryPrefix(name), "." + name + ".tmp"};
  Hidden().ForEach(dir, [&](const std::string& entry) {
    for (const std::string& prefix : prefixes) {
      if (entry.compare(0, prefix.size(), prefix) != 0) continue;
      const long pid = PidAfter(entry, prefix.size());
      if (pid <= 0 || pid == getpid()) continue;
      if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // Still running.
      unlink((dir / entry).c_str());
      return true;
    }
    return false;
  });
}

}  // namespace headmotion
