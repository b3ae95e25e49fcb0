// A child process fed through its standard input, its standard error collected: how the video
// writer drives ffmpeg without linking it.
//
// Standard input is one end of a Unix socket pair written with MSG_NOSIGNAL, so that a child
// that exits early makes Write fail with EPIPE instead of raising SIGPIPE in this process (and
// without changing the process's signal dispositions). Standard error is drained by a thread so
// that a chatty child can never block on a full pipe while this process blocks on writing.
// The child runs in its own process group, so that killing it also ends anything it started
// (which could otherwise hold the error pipe open). Writing and waiting give up after a stall
// timeout: a child that stops reading or never exits is killed rather than waited for forever.
// The destructor kills and reaps a child still running: no zombies on any path.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "headmotion/core/file_safety.h"
#include "headmotion/core/result.h"

namespace headmotion::render {

class Subprocess {
 public:
  Subprocess() = default;
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;
  ~Subprocess();

  // Starts `executable` (a path) with `args` (argv[1...]); standard output goes to /dev/null.
  Status Start(const std::string& executable, const std::vector<std::string>& args);

  // Writes all of `size` bytes to the child's standard input. Fails (kIo) when the child has
  // closed it or exited, or has read nothing for `timeout_s` seconds.
  Status Write(const void* data, size_t size, double timeout_s);

  // Closes standard input, waits for the child and returns its exit code (128 + signal when a
  // signal ended it). A child still running after `timeout_s` seconds is killed (kIo).
  Result<int> Finish(double timeout_s);

  // Kills the child (SIGKILL) and reaps it.
  void Kill();

  // Everything the child wrote on standard error (the last 64 KiB), complete after Finish.
  const std::string& error_output() const { return error_output_; }
  // Its last non-empty line, for one-line error messages.
  std::string LastErrorLine() const;

 private:
  void CloseInput();
  void JoinReader();

  pid_t pid_ = -1;
  std::unique_ptr<KillOnInterrupt> kill_on_interrupt_;
  int input_fd_ = -1;
  std::thread reader_;
  std::string error_output_;
};

}  // namespace headmotion::render
