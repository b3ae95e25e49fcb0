// The audio sources of `headmotion live`, behind one interface: raw PCM from a file
// descriptor (standard input), an audio file decoded block by block (as fast as it decodes,
// or paced at its own speed), and a microphone through PortAudio. Each hands out mono float
// blocks (full scale 1) as they arrive; none of them waits by spinning.
//
//   InstallStopHandler();                      // stop_request.h: Ctrl-C ends the reading
//   Result<std::unique_ptr<LiveInput>> in = OpenPcm(STDIN_FILENO, "-", 16000,
//   SampleFormat::kS16le); std::vector<float> block; for (;;) {
//     Result<bool> more = (*in)->Read(block);
//     if (!more) fail(more.error());
//     if (!*more) break;                       // the end of the input, or a stop request
//     use(block);
//   }
//   RestoreSignalHandlers();                   // the cleanup of temporaries, for the writes
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/synthesis/cues.h"

namespace headmotion::cli {

class LiveInput {
 public:
  virtual ~LiveInput() = default;
  // Samples per second of the blocks Read gives.
  virtual double sample_rate() const = 0;
  // The input as errors and messages name it ("-", the file, "microphone NAME").
  virtual const std::string& name() const = 0;
  // Replaces `block` with the samples that arrived next (at least one) and returns true;
  // returns false at the end of the input or once a stop was requested (StopRequested).
  // Blocks until samples arrive. Errors name the input.
  virtual Result<bool> Read(std::vector<float>& block) = 0;
  // What went wrong without ending the input (a partial sample at the end, audio the
  // microphone lost), one line each; complete once Read has returned false.
  virtual std::vector<std::string> warnings() const { return {}; }
};

enum class SampleFormat { kS16le, kF32le };

// Raw mono PCM read from `fd` (standard input: "-") in blocks of 10 ms or whatever has
// arrived: blocking reads, so that a stalled producer costs no CPU. A byte count that ends
// inside a sample drops that sample, with a warning.
Result<std::unique_ptr<LiveInput>> OpenPcm(int fd, const std::string& name, double sample_rate,
                                           SampleFormat format);

// An audio file (anything audio::MonoStream decodes), mixed to mono and resampled to
// `sample_rate` (0: the file's own rate). Blocks come as fast as they decode, or with
// `realtime` in 10 ms blocks, each when the time it ends has passed since the first Read
// (slept for, as a microphone would deliver them).
Result<std::unique_ptr<LiveInput>> OpenAudioFile(const std::string& path, double sample_rate,
                                                 bool realtime);

// A microphone: `device` is an input device's index or a part of its name (case-insensitive;
// it must name one device), empty for the default input device; recorded in mono at
// `sample_rate` (0: the device's default rate) in blocks of 10 ms. Fails with one line
// beginning "no audio input device" where there is none.
Result<std::unique_ptr<LiveInput>> OpenMicrophone(const std::string& device, double sample_rate);

struct InputDevice {
  int index = 0;
  std::string name;
  std::string host_api;  // "ALSA", "JACK Audio Connection Kit", ...
  double default_rate_hz = 0.0;
  int max_input_channels = 0;
  bool is_default = false;
};
// The devices that can record (at least one input channel). Fails as OpenMicrophone does
// where there is none.
Result<std::vector<InputDevice>> ListInputDevices();

// Cues as JSON lines (one cue object per line, docs/formats/cues.md) from a file or a FIFO,
// read without blocking as they arrive: `live --cues`. A FIFO without a writer yet, or one
// whose writer has gone, is read again at the next Poll (a new writer may come).
class CueLines {
 public:
  // Fails, naming the file, when it cannot be opened for reading.
  static Result<CueLines> Open(const std::string& path);
  CueLines(CueLines&& other) noexcept;
  CueLines& operator=(CueLines&&) = delete;
  ~CueLines();
  // Appends the cues of the complete lines that have arrived (blank lines skipped); with
  // `at_end`, also a last line without its line end. A bad line fails, naming the file and
  // the line.
  Status Poll(std::vector<synthesis::Cue>& out, bool at_end = false);

 private:
  CueLines(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  Status Parse(std::string_view line, std::vector<synthesis::Cue>& out);
  int fd_ = -1;
  std::string path_;
  std::string pending_;  // A line not complete yet.
  int64_t line_ = 0;     // Lines parsed.
};

// Cues as OSC messages over UDP (synthesis/osc_cues.h, docs/formats/cues.md, "OSC"): `live
// --cues osc://[HOST]:PORT`, a socket bound to HOST (127.0.0.1 when none is named; port 0
// picks a free one) and read without blocking.
class OscCues {
 public:
  // True when `text` names an OSC endpoint (osc://...) rather than a file.
  static bool IsUrl(const std::string& text);
  // Fails with one line naming the URL: malformed, a host that does not resolve, a port out of
  // range or in use.
  static Result<OscCues> Open(const std::string& url);
  OscCues(OscCues&& other) noexcept;
  OscCues& operator=(OscCues&&) = delete;
  ~OscCues();
  // The address bound, e.g. "osc://127.0.0.1:9001" (the port chosen when 0 was asked for).
  const std::string& address() const { return address_; }
  // Reads the datagrams that have arrived (at most 256 a call; the socket's buffer keeps the
  // rest): appends the cues they hold, timed `now_s` when they name no time, and for each
  // datagram that holds none (not OSC, an unknown address, wrong arguments) one error naming
  // the address to `rejected`.
  void Poll(double now_s, std::vector<synthesis::Cue>& out, std::vector<Error>& rejected);

 private:
  OscCues(int fd, std::string address) : fd_(fd), address_(std::move(address)) {}
  int fd_ = -1;
  std::string address_;
};

}  // namespace headmotion::cli
