// headmotion core: programs run as child processes whose output is read back (ffprobe, ffmpeg,
// the face-landmark tracker of the video importer), never linked.
//
//   std::vector<ChildCommand> pipeline = {{"/usr/bin/ffmpeg", {"-i", "clip.mp4", ...}},
//                                         {"/usr/bin/node", {"track.mjs", ...}}};
//   Result<std::vector<ChildOutcome>> done = RunPipeline(pipeline, [&](std::string_view bytes) {
//     return parser.Feed(bytes);   // an error stops (kills) the pipeline
//   });
//
// Each command's standard output feeds the next one's standard input (the first reads
// /dev/null); the last one's output is handed to the callback as it arrives. Every child runs
// in its own process group, so that ending it also ends what it started (a browser), and is
// registered with the interrupt cleanup (file_safety.h). A pipeline that writes nothing on any
// stream for `stall_timeout_s` is killed. Every child is reaped on every path.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/file_safety.h"
#include "headmotion/core/result.h"

namespace headmotion {

// The executable `name` would run as: itself when it holds a '/', else the first match on
// PATH. kNotFound when there is none.
Result<std::string> FindProgram(const std::string& name);

struct ChildCommand {
  std::string executable;  // A path (FindProgram).
  std::vector<std::string> args;
};

// A started child: its process id and its registration with the interrupt cleanup.
struct StartedChild {
  int pid = -1;
  std::unique_ptr<KillOnInterrupt> kill_on_interrupt;
};

// Starts `command` in a process group of its own (so that ending it ends what it started),
// with the default handling of SIGPIPE, SIGINT and SIGTERM and an empty signal mask whatever
// this process set, its standard input, output and error on the given descriptors (-1:
// /dev/null), and registered with the interrupt cleanup (file_safety.h) before a SIGINT or
// SIGTERM of this process can act. The descriptors stay open in this process. Fails (kIo,
// naming the executable) when it cannot be started. RunPipeline and the video writer of
// render start their children with it.
Result<StartedChild> StartChild(const ChildCommand& command, int input_fd, int output_fd,
                                int error_fd);

struct ChildOutcome {
  int exit_code = 0;         // 128 + signal when a signal ended it.
  std::string error_output;  // Its standard error, the last 64 KiB.
  std::string LastErrorLine() const;
};

struct PipelineOptions {
  // Seconds without a byte on any stream after which every child is killed (kIo).
  double stall_timeout_s = 300.0;
};

// Runs the pipeline to its end and returns one outcome per command, whatever their exit codes
// (the caller judges them). Fails when a child cannot be started, on a stall, or with the
// callback's error; the children are killed then.
Result<std::vector<ChildOutcome>> RunPipeline(
    std::span<const ChildCommand> commands,
    const std::function<Status(std::string_view bytes)>& on_output,
    const PipelineOptions& options = {});

// One command; its standard output is returned (at most `max_output_bytes`, beyond which it
// fails) along with the outcome.
struct CapturedRun {
  ChildOutcome outcome;
  std::string output;
};
Result<CapturedRun> RunCapture(const ChildCommand& command, size_t max_output_bytes,
                               const PipelineOptions& options = {});

}  // namespace headmotion
