#include "headmotion/core/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>

#include "headmotion/core/file_safety.h"
#include "headmotion/core/text.h"

extern char** environ;

namespace headmotion {
namespace {

constexpr size_t kMaxChildErrorOutput = 64 * 1024;

std::string ErrnoText(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

struct Child {
  pid_t pid = -1;
  std::unique_ptr<KillOnInterrupt> kill_on_interrupt;
  int error_fd = -1;
  ChildOutcome outcome;
};

void CloseFd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

// Kills and reaps whatever is still running; closes every descriptor left open.
void EndAll(std::vector<Child>& children, int& output_fd) {
  CloseFd(output_fd);
  for (Child& child : children) {
    CloseFd(child.error_fd);
    if (child.pid > 0) {
      kill(-child.pid, SIGKILL);
      kill(child.pid, SIGKILL);
      int status = 0;
      while (waitpid(child.pid, &status, 0) < 0 && errno == EINTR) {
      }
      child.pid = -1;
    }
    child.kill_on_interrupt.reset();
  }
}

Status Spawn(const ChildCommand& command, int input_fd, int output_fd, Child& child) {
  int error_pipe[2];
  if (pipe2(error_pipe, O_CLOEXEC) != 0) return MakeError(ErrorCode::kIo, ErrnoText("pipe"));
  Result<StartedChild> started = StartChild(command, input_fd, output_fd, error_pipe[1]);
  close(error_pipe[1]);
  if (!started) {
    close(error_pipe[0]);
    return started.error();
  }
  child.pid = started->pid;
  child.kill_on_interrupt = std::move(started->kill_on_interrupt);
  child.error_fd = error_pipe[0];
  fcntl(child.error_fd, F_SETFL, fcntl(child.error_fd, F_GETFL) | O_NONBLOCK);
  return Status::Ok();
}

}  // namespace

Result<StartedChild> StartChild(const ChildCommand& command, int input_fd, int output_fd,
                                int error_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::array<std::pair<int, int>, 3> streams = {
      {{input_fd, STDIN_FILENO}, {output_fd, STDOUT_FILENO}, {error_fd, STDERR_FILENO}}};
  for (const auto& [fd, target] : streams) {
    if (fd >= 0) {
      posix_spawn_file_actions_adddup2(&actions, fd, target);
    } else {
      posix_spawn_file_actions_addopen(&actions, target, "/dev/null",
                                       target == STDIN_FILENO ? O_RDONLY : O_WRONLY, 0);
    }
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigemptyset(&empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(command.executable.c_str()));
  for (const std::string& a : command.args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  StartedChild child;
  pid_t pid = -1;
  int rc = 0;
  {
    // A SIGINT / SIGTERM between the start and the registration waits for the registration,
    // so that the cleanup kills the child before removing its output.
    DeferInterrupts hold;
    rc = posix_spawn(&pid, command.executable.c_str(), &actions, &attr, argv.data(), environ);
    if (rc == 0) child.kill_on_interrupt = std::make_unique<KillOnInterrupt>(pid);
  }
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    return MakeError(ErrorCode::kIo, command.executable, "",
                     std::string("cannot start: ") + std::strerror(rc));
  }
  child.pid = pid;
  return child;
}

Result<std::string> FindProgram(const std::string& name) {
  if (name.empty()) return MakeError(ErrorCode::kInvalidArgument, "empty program name");
  if (name.find('/') != std::string::npos) {
    if (access(name.c_str(), X_OK) == 0) return name;
    return MakeError(ErrorCode::kNotFound, name, "", "program not found or not executable");
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  for (std::string_view dir : Split(dirs, ':')) {
    std::string candidate = (dir.empty() ? std::string(".") : std::string(dir)) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return MakeError(ErrorCode::kNotFound, "'" + name + "' not found on PATH");
}

std::string ChildOutcome::LastErrorLine() const {
  std::string_view text = error_output;
  while (!text.empty()) {
    size_t end = text.find_last_not_of(" \t\r\n");
    if (end == std::string_view::npos) break;
    text = text.substr(0, end + 1);
    size_t start = text.find_last_of('\n');
    std::string_view line = start == std::string_view::npos ? text : text.substr(start + 1);
    if (!line.empty()) return std::string(line);
    text = text.substr(0, start);
  }
  return "";
}

Result<std::vector<ChildOutcome>> RunPipeline(
    std::span<const ChildCommand> commands,
    const std::function<Status(std::string_view bytes)>& on_output,
    const PipelineOptions& options) {
  HM_ASSERT(!commands.empty());
  std::vector<Child> children(commands.size());
  int output_fd = -1;  // The last child's standard output, read here.
  int input_fd = -1;   // The next child's standard input.
  for (size_t i = 0; i < commands.size(); ++i) {
    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) {
      CloseFd(input_fd);
      EndAll(children, output_fd);
      return MakeError(ErrorCode::kIo, ErrnoText("pipe"));
    }
    Status started = Spawn(commands[i], input_fd, out[1], children[i]);
    CloseFd(input_fd);
    close(out[1]);
    if (!started) {
      close(out[0]);
      EndAll(children, output_fd);
      return started.error();
    }
    input_fd = out[0];
  }
  output_fd = input_fd;
  fcntl(output_fd, F_SETFL, fcntl(output_fd, F_GETFL) | O_NONBLOCK);

  const int timeout_ms = static_cast<int>(std::min(options.stall_timeout_s, 1e6) * 1000.0);
  std::vector<char> buffer(1 << 16);
  for (;;) {
    std::vector<pollfd> fds;
    std::vector<int> owner;  // -1: the output; else the child whose standard error it is.
    if (output_fd >= 0) {
      fds.push_back({output_fd, POLLIN, 0});
      owner.push_back(-1);
    }
    for (size_t i = 0; i < children.size(); ++i) {
      if (children[i].error_fd >= 0) {
        fds.push_back({children[i].error_fd, POLLIN, 0});
        owner.push_back(static_cast<int>(i));
      }
    }
    if (fds.empty()) break;
    const int ready = poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) {
      Error e = MakeError(ErrorCode::kIo, ErrnoText("poll"));
      EndAll(children, output_fd);
      return e;
    }
    if (ready == 0) {
      EndAll(children, output_fd);
      return MakeError(ErrorCode::kIo, commands.back().executable, "",
                       "no output for " + FormatDouble(options.stall_timeout_s, 4) + " s; stopped");
    }
    for (size_t k = 0; k < fds.size(); ++k) {
      if (fds[k].revents == 0) continue;
      int& fd = owner[k] < 0 ? output_fd : children[owner[k]].error_fd;
      const ssize_t n = read(fd, buffer.data(), buffer.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {
        CloseFd(fd);
        continue;
      }
      if (owner[k] < 0) {
        Status fed = on_output(std::string_view(buffer.data(), static_cast<size_t>(n)));
        if (!fed) {
          EndAll(children, output_fd);
          return fed.error();
        }
      } else {
        std::string& text = children[owner[k]].outcome.error_output;
        text.append(buffer.data(), static_cast<size_t>(n));
        if (text.size() > 2 * kMaxChildErrorOutput) {
          text.erase(0, text.size() - kMaxChildErrorOutput);
        }
      }
    }
  }
  std::vector<ChildOutcome> outcomes;
  for (Child& child : children) {
    int status = 0;
    while (waitpid(child.pid, &status, 0) < 0 && errno == EINTR) {
    }
    child.pid = -1;
    child.kill_on_interrupt.reset();
    child.outcome.exit_code = WIFEXITED(status)     ? WEXITSTATUS(status)
                              : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                    : 1;
    outcomes.push_back(std::move(child.outcome));
  }
  return outcomes;
}

Result<CapturedRun> RunCapture(const ChildCommand& command, size_t max_output_bytes,
                               const PipelineOptions& options) {
  CapturedRun run;
  Result<std::vector<ChildOutcome>> done = RunPipeline(
      std::span<const ChildCommand>(&command, 1),
      [&](std::string_view bytes) -> Status {
        if (run.output.size() + bytes.size() > max_output_bytes) {
          return MakeError(ErrorCode::kIo, command.executable, "",
                           "more than " + std::to_string(max_output_bytes) + " bytes of output");
        }
        run.output.append(bytes);
        return Status::Ok();
      },
      options);
  if (!done) return done.error();
  run.outcome = std::move(done->front());
  return run;
}

}  // namespace headmotion
