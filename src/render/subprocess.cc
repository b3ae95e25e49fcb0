#include "render/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "headmotion/core/child_process.h"
#include "headmotion/core/text.h"

namespace headmotion::render {
namespace {

constexpr size_t kMaxErrorOutput = 64 * 1024;

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

Subprocess::~Subprocess() {
  if (pid_ > 0) Kill();
  CloseInput();
  JoinReader();
}

Status Subprocess::Start(const std::string& executable, const std::vector<std::string>& args) {
  HM_ASSERT(pid_ < 0);
  int input[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, input) != 0) {
    return MakeError(ErrorCode::kIo, Errno("socketpair"));
  }
  // The child only reads; this process only writes.
  shutdown(input[0], SHUT_WR);
  shutdown(input[1], SHUT_RD);
  int error_pipe[2];
  if (pipe2(error_pipe, O_CLOEXEC) != 0) {
    Error e = MakeError(ErrorCode::kIo, Errno("pipe"));
    close(input[0]);
    close(input[1]);
    return e;
  }
  // The child only reads its standard input; its standard output goes to /dev/null. SIGINT /
  // SIGTERM of this process end the child too (StartChild registers it): it runs in its own
  // process group, out of reach of a terminal's Ctrl-C, and would otherwise finish writing
  // its output.
  Result<StartedChild> started = StartChild({executable, args}, input[0], -1, error_pipe[1]);
  close(input[0]);
  close(error_pipe[1]);
  if (!started) {
    close(input[1]);
    close(error_pipe[0]);
    return started.error();
  }
  pid_ = started->pid;
  kill_on_interrupt_ = std::move(started->kill_on_interrupt);
  input_fd_ = input[1];
  // Non-blocking, so that a child that stops reading is noticed by the timeout in Write.
  fcntl(input_fd_, F_SETFL, fcntl(input_fd_, F_GETFL) | O_NONBLOCK);
  const int error_fd = error_pipe[0];
  reader_ = std::thread([this, error_fd] {
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(error_fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      error_output_.append(buffer, static_cast<size_t>(n));
      if (error_output_.size() > 2 * kMaxErrorOutput) {
        error_output_.erase(0, error_output_.size() - kMaxErrorOutput);
      }
    }
    close(error_fd);
  });
  return Status::Ok();
}

Status Subprocess::Write(const void* data, size_t size, double timeout_s) {
  if (input_fd_ < 0) return MakeError(ErrorCode::kIo, "the child's input is closed");
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = send(input_fd_, p, size, MSG_NOSIGNAL);
    if (n >= 0) {
      p += n;
      size -= static_cast<size_t>(n);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      pollfd fd{input_fd_, POLLOUT, 0};
      const int ready = poll(&fd, 1, static_cast<int>(timeout_s * 1000.0));
      if (ready == 0) {
        return MakeError(ErrorCode::kIo, "the program read nothing for " +
                                             FormatDouble(timeout_s, 3) + " s (stalled)");
      }
      continue;  // Writable, hung up or interrupted: the next send tells which.
    }
    return MakeError(ErrorCode::kIo, errno == EPIPE || errno == ECONNRESET
                                         ? std::string("the program stopped reading its input")
                                         : Errno("write"));
  }
  return Status::Ok();
}

void Subprocess::CloseInput() {
  if (input_fd_ >= 0) {
    close(input_fd_);
    input_fd_ = -1;
  }
}

void Subprocess::JoinReader() {
  if (reader_.joinable()) reader_.join();
}

Result<int> Subprocess::Finish(double timeout_s) {
  CloseInput();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) break;
    if (r < 0 && errno != EINTR) {
      Error e = MakeError(ErrorCode::kIo, Errno("waitpid"));
      Kill();
      return e;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      Kill();
      return MakeError(ErrorCode::kIo, "the program did not finish within " +
                                           FormatDouble(timeout_s, 3) + " s after its input ended");
    }
    usleep(5000);
  }
  pid_ = -1;
  kill_on_interrupt_.reset();
  JoinReader();
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

void Subprocess::Kill() {
  if (pid_ <= 0) return;
  // The whole group: whatever the child started dies with it and releases the error pipe.
  kill(-pid_, SIGKILL);
  kill(pid_, SIGKILL);
  CloseInput();
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  kill_on_interrupt_.reset();
  JoinReader();
}

std::string Subprocess::LastErrorLine() const {
  std::string_view text = error_output_;
  while (!text.empty()) {
    size_t end = text.find_last_not_of("\r\n ");
    if (end == std::string_view::npos) return "";
    text = text.substr(0, end + 1);
    size_t start = text.find_last_of("\r\n");
    std::string_view line = Trim(start == std::string_view::npos ? text : text.substr(start + 1));
    if (!line.empty()) return std::string(line);
    text = text.substr(0, start == std::string_view::npos ? 0 : start);
  }
  return "";
}

}  // namespace headmotion::render
