#include "live_input.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <portaudio.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <thread>
#include <utility>

#include "headmotion/audio/decode.h"
#include "headmotion/core/system_library.h"
#include "headmotion/core/text.h"
#include "headmotion/synthesis/osc_cues.h"
#include "stop_request.h"

namespace headmotion::cli {
namespace {

// Blocks of this many seconds: the pace of a microphone and of a paced file, and the most a
// read of standard input waits to gather.
constexpr double kBlockSeconds = 0.01;

size_t BlockSamples(double sample_rate) {
  return std::max<size_t>(1, static_cast<size_t>(std::lround(sample_rate * kBlockSeconds)));
}

// ---------------------------------------------------------------------------------------------
// Raw PCM from a file descriptor.

class PcmInput final : public LiveInput {
 public:
  PcmInput(int fd, std::string name, double sample_rate, SampleFormat format)
      : fd_(fd),
        name_(std::move(name)),
        sample_rate_(sample_rate),
        format_(format),
        bytes_per_sample_(format == SampleFormat::kS16le ? 2 : 4),
        buffer_(BlockSamples(sample_rate) * bytes_per_sample_) {}

  double sample_rate() const override { return sample_rate_; }
  const std::string& name() const override { return name_; }
  std::vector<std::string> warnings() const override { return warnings_; }

  Result<bool> Read(std::vector<float>& block) override {
    while (!ended_) {
      if (StopRequested()) return false;
      pollfd waits[2] = {{fd_, POLLIN, 0}, {StopWakeFd(), POLLIN, 0}};
      if (poll(waits, 2, -1) < 0) {
        if (errno == EINTR) continue;
        return MakeError(ErrorCode::kIo, name_, "",
                         std::string("cannot wait for input: ") + std::strerror(errno));
      }
      if (waits[1].revents != 0) return false;
      const ssize_t got = read(fd_, buffer_.data() + carry_, buffer_.size() - carry_);
      if (got < 0) {
        if (errno == EINTR || errno == EAGAIN) continue;
        return MakeError(ErrorCode::kIo, name_, "",
                         std::string("cannot read: ") + std::strerror(errno));
      }
      if (got == 0) {
        ended_ = true;
        if (carry_ > 0) {
          warnings_.push_back(name_ + ": the input ended inside a sample: its last " +
                              std::to_string(carry_) + " byte" + (carry_ == 1 ? "" : "s") +
                              " (of " + std::to_string(bytes_per_sample_) + " per sample) dropped");
        }
        break;
      }
      const size_t have = carry_ + static_cast<size_t>(got);
      const size_t samples = have / bytes_per_sample_;
      carry_ = have - samples * bytes_per_sample_;
      if (samples == 0) continue;
      block.resize(samples);
      const unsigned char* b = buffer_.data();
      for (size_t i = 0; i < samples; ++i, b += bytes_per_sample_) block[i] = Decode(b);
      std::memmove(buffer_.data(), buffer_.data() + samples * bytes_per_sample_, carry_);
      return true;
    }
    return false;
  }

 private:
  // Little-endian bytes assembled by value, whatever the host's byte order.
  float Decode(const unsigned char* b) const {
    if (format_ == SampleFormat::kS16le) {
      const auto v = static_cast<int16_t>(static_cast<uint16_t>(b[0] | (b[1] << 8)));
      return static_cast<float>(v) / 32768.0f;
    }
    const uint32_t bits =
        uint32_t{b[0]} | (uint32_t{b[1]} << 8) | (uint32_t{b[2]} << 16) | (uint32_t{b[3]} << 24);
    float f;
    std::memcpy(&f, &bits, sizeof(f));
    return f;
  }

  int fd_;
  std::string name_;
  double sample_rate_;
  SampleFormat format_;
  size_t bytes_per_sample_;
  std::vector<unsigned char> buffer_;
  size_t carry_ = 0;  // Bytes of a partial sample at the start of buffer_.
  bool ended_ = false;
  std::vector<std::string> warnings_;
};

// ---------------------------------------------------------------------------------------------
// An audio file, decoded block by block.

class FileInput final : public LiveInput {
 public:
  FileInput(audio::MonoStream stream, std::string name, bool realtime)
      : stream_(std::move(stream)),
        name_(std::move(name)),
        realtime_(realtime),
        block_(BlockSamples(stream_.sample_rate())) {}

  double sample_rate() const override { return stream_.sample_rate(); }
  const std::string& name() const override { return name_; }

  Result<bool> Read(std::vector<float>& block) override {
    if (StopRequested()) return false;
    // Decoded blocks are large; a paced file hands them out 10 ms at a time.
    while (!ended_ &&
           (pending_.size() - at_ == 0 || (realtime_ && pending_.size() - at_ < block_))) {
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(at_));
      at_ = 0;
      Result<bool> more = stream_.Read(pending_);
      if (!more) return more.error();
      ended_ = !*more;
    }
    const size_t left = pending_.size() - at_;
    if (left == 0) return false;
    const size_t n = realtime_ ? std::min(block_, left) : left;
    block.assign(pending_.begin() + static_cast<std::ptrdiff_t>(at_),
                 pending_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
    at_ += n;
    if (realtime_) {
      // Each block is handed out when its last sample would have been heard.
      const auto now = std::chrono::steady_clock::now();
      if (delivered_ == 0) start_ = now;
      delivered_ += static_cast<int64_t>(n);
      const std::chrono::duration<double> due(static_cast<double>(delivered_) / sample_rate());
      std::this_thread::sleep_until(start_ +
                                    std::chrono::duration_cast<std::chrono::nanoseconds>(due));
    }
    return true;
  }

 private:
  audio::MonoStream stream_;
  std::string name_;
  bool realtime_;
  size_t block_;
  std::vector<float> pending_;
  size_t at_ = 0;
  bool ended_ = false;
  std::chrono::steady_clock::time_point start_;
  int64_t delivered_ = 0;
};

// ---------------------------------------------------------------------------------------------
// PortAudio.

// ALSA and JACK write diagnostics to stderr while PortAudio probes them (every card, every
// plugin of the ALSA configuration, a JACK server that is not running): standard error is
// pointed at /dev/null around those calls, so that a failure is reported as one line.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) dup2(null, STDERR_FILENO);
    if (null >= 0) close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      dup2(saved_, STDERR_FILENO);
      close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

Error NoDevice(const std::string& why) {
  return MakeError(ErrorCode::kNotFound, "no audio input device (" + why + ")");
}

// PortAudio, opened when a microphone is first asked for (headmotion/core/system_library.h).
#define HEADMOTION_PORTAUDIO_FUNCTIONS(X)                                                          \
  X(Pa_AbortStream)                                                                                \
  X(Pa_CloseStream)                                                                                \
  X(Pa_GetDefaultInputDevice)                                                                      \
  X(Pa_GetDeviceCount) X(Pa_GetDeviceInfo) X(Pa_GetErrorText) X(Pa_GetHostApiInfo)                 \
      X(Pa_Initialize) X(Pa_IsFormatSupported) X(Pa_OpenStream) X(Pa_ReadStream) X(Pa_StartStream) \
          X(Pa_Terminate)

struct PortAudioLibrary {
  HEADMOTION_PORTAUDIO_FUNCTIONS(HEADMOTION_FUNCTION_SLOT)
};

HEADMOTION_DEFINE_LIBRARY_LOADER(LoadPortAudio, PortAudioLibrary, HEADMOTION_PORTAUDIO_SONAME,
                                 HEADMOTION_PORTAUDIO_PACKAGE, HEADMOTION_PORTAUDIO_FUNCTIONS)

// The functions; only called once a PortAudioSession has started, which loaded them.
const PortAudioLibrary& Pa() { return headmotion::internal::FunctionsOrExit(LoadPortAudio()); }

// One Pa_Initialize, matched by its Pa_Terminate.
class PortAudioSession {
 public:
  static Result<std::unique_ptr<PortAudioSession>> Start() {
    if (const Status& loaded = LoadPortAudio().status; !loaded) {
      return NoDevice(loaded.error().message);
    }
    PaError e;
    {
      QuietStderr quiet;
      e = Pa().Pa_Initialize();
    }
    if (e != paNoError) {
      return NoDevice(std::string("PortAudio cannot start: ") + Pa().Pa_GetErrorText(e));
    }
    return std::unique_ptr<PortAudioSession>(new PortAudioSession);
  }
  ~PortAudioSession() {
    QuietStderr quiet;
    Pa().Pa_Terminate();
  }
  PortAudioSession(const PortAudioSession&) = delete;
  PortAudioSession& operator=(const PortAudioSession&) = delete;

 private:
  PortAudioSession() = default;
};

Result<std::vector<InputDevice>> InputDevices() {
  const PaDeviceIndex count = Pa().Pa_GetDeviceCount();
  if (count < 0) {
    return NoDevice(std::string("PortAudio cannot list devices: ") + Pa().Pa_GetErrorText(count));
  }
  const PaDeviceIndex default_input = Pa().Pa_GetDefaultInputDevice();
  std::vector<InputDevice> devices;
  for (PaDeviceIndex i = 0; i < count; ++i) {
    const PaDeviceInfo* info = Pa().Pa_GetDeviceInfo(i);
    if (info == nullptr || info->maxInputChannels < 1) continue;
    const PaHostApiInfo* api = Pa().Pa_GetHostApiInfo(info->hostApi);
    devices.push_back({.index = i,
                       .name = info->name ? info->name : "",
                       .host_api = api && api->name ? api->name : "",
                       .default_rate_hz = info->defaultSampleRate,
                       .max_input_channels = info->maxInputChannels,
                       .is_default = i == default_input});
  }
  if (devices.empty()) {
    return NoDevice(count == 0 ? "PortAudio found no sound device"
                               : "PortAudio found " + std::to_string(count) + " sound device" +
                                     (count == 1 ? "" : "s") + ", none that records");
  }
  return devices;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

Result<InputDevice> FindDevice(const std::vector<InputDevice>& devices, const std::string& wanted) {
  if (wanted.empty()) {
    for (const InputDevice& d : devices) {
      if (d.is_default) return d;
    }
    return NoDevice(
        "PortAudio names no default input device; choose one with --mic DEVICE "
        "(headmotion live --list-devices)");
  }
  if (AllDigits(wanted)) {
    for (const InputDevice& d : devices) {
      if (std::to_string(d.index) == wanted) return d;
    }
    return MakeError(ErrorCode::kNotFound, "--mic " + wanted + ": no input device has index " +
                                               wanted + " (headmotion live --list-devices)");
  }
  std::vector<const InputDevice*> found;
  for (const InputDevice& d : devices) {
    if (Lower(d.name).find(Lower(wanted)) != std::string::npos) found.push_back(&d);
  }
  if (found.size() == 1) return *found.front();
  if (found.empty()) {
    return MakeError(ErrorCode::kNotFound, "--mic " + wanted +
                                               ": no input device's name contains '" + wanted +
                                               "' (headmotion live --list-devices)");
  }
  std::string names;
  for (const InputDevice* d : found) {
    names += (names.empty() ? "" : ", ") + std::to_string(d->index) + " '" + d->name + "'";
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "--mic " + wanted + ": " + std::to_string(found.size()) +
                       " input devices match (" + names + "); give the index");
}

class MicInput final : public LiveInput {
 public:
  MicInput(std::unique_ptr<PortAudioSession> session, PaStream* stream, std::string name,
           double sample_rate)
      : session_(std::move(session)),
        stream_(stream),
        name_(std::move(name)),
        sample_rate_(sample_rate),
        block_(BlockSamples(sample_rate)) {}
  ~MicInput() override {
    QuietStderr quiet;
    if (started_) Pa().Pa_AbortStream(stream_);
    Pa().Pa_CloseStream(stream_);
  }

  double sample_rate() const override { return sample_rate_; }
  const std::string& name() const override { return name_; }
  std::vector<std::string> warnings() const override {
    if (overflows_ == 0) return {};
    return {name_ + ": audio was lost " + std::to_string(overflows_) + " time" +
            (overflows_ == 1 ? "" : "s") + " (the input overflowed)"};
  }

  Result<bool> Read(std::vector<float>& block) override {
    if (StopRequested()) return false;
    if (!started_) {
      // Started at the first read, so that nothing overflows while the command sets up.
      if (PaError e = Pa().Pa_StartStream(stream_); e != paNoError) {
        return MakeError(ErrorCode::kIo, name_, "",
                         std::string("cannot start recording: ") + Pa().Pa_GetErrorText(e));
      }
      started_ = true;
    }
    block.resize(block_);
    const PaError e = Pa().Pa_ReadStream(stream_, block.data(), static_cast<unsigned long>(block_));
    if (e == paInputOverflowed) {
      ++overflows_;
    } else if (e != paNoError) {
      if (StopRequested()) return false;  // The wait was interrupted by the stop signal.
      return MakeError(ErrorCode::kIo, name_, "",
                       std::string("recording failed: ") + Pa().Pa_GetErrorText(e));
    }
    return true;
  }

 private:
  std::unique_ptr<PortAudioSession> session_;
  PaStream* stream_;
  std::string name_;
  double sample_rate_;
  size_t block_;
  bool started_ = false;
  int64_t overflows_ = 0;
};

}  // namespace

Result<std::unique_ptr<LiveInput>> OpenPcm(int fd, const std::string& name, double sample_rate,
                                           SampleFormat format) {
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate)) {
    return MakeError(ErrorCode::kInvalidArgument, name, "",
                     "the sample rate must be positive, not " + FormatDouble(sample_rate, 6));
  }
  return std::unique_ptr<LiveInput>(new PcmInput(fd, name, sample_rate, format));
}

Result<std::unique_ptr<LiveInput>> OpenAudioFile(const std::string& path, double sample_rate,
                                                 bool realtime) {
  audio::DecodeOptions options;
  options.target_rate_hz = sample_rate;
  Result<audio::MonoStream> stream = audio::MonoStream::Open(path, options);
  if (!stream) return stream.error();
  return std::unique_ptr<LiveInput>(new FileInput(std::move(*stream), path, realtime));
}

Result<std::unique_ptr<LiveInput>> OpenMicrophone(const std::string& device, double sample_rate) {
  Result<std::unique_ptr<PortAudioSession>> session = PortAudioSession::Start();
  if (!session) return session.error();
  Result<std::vector<InputDevice>> devices = InputDevices();
  if (!devices) return devices.error();
  Result<InputDevice> chosen = FindDevice(*devices, device);
  if (!chosen) return chosen.error();
  const std::string name =
      "microphone " + std::to_string(chosen->index) + " '" + chosen->name + "'";
  const double rate = sample_rate > 0.0 ? sample_rate : chosen->default_rate_hz;
  const PaDeviceInfo* info = Pa().Pa_GetDeviceInfo(chosen->index);
  PaStreamParameters input{};
  input.device = chosen->index;
  input.channelCount = 1;
  input.sampleFormat = paFloat32;
  input.suggestedLatency = info ? info->defaultLowInputLatency : 0.0;
  PaStream* stream = nullptr;
  PaError e;
  {
    QuietStderr quiet;
    e = Pa().Pa_IsFormatSupported(&input, nullptr, rate);
    if (e == paFormatIsSupported) {
      e = Pa().Pa_OpenStream(&stream, &input, nullptr, rate,
                             static_cast<unsigned long>(BlockSamples(rate)), paClipOff, nullptr,
                             nullptr);
    }
  }
  if (e != paNoError) {
    return MakeError(
        ErrorCode::kUnsupported, name, "",
        "cannot record mono at " + FormatDouble(rate, 6) + " Hz: " + Pa().Pa_GetErrorText(e));
  }
  return std::unique_ptr<LiveInput>(new MicInput(std::move(*session), stream, name, rate));
}

Result<std::vector<InputDevice>> ListInputDevices() {
  Result<std::unique_ptr<PortAudioSession>> session = PortAudioSession::Start();
  if (!session) return session.error();
  return InputDevices();
}

// A cue line longer than this is no cue: the input is refused rather than held without end.
constexpr size_t kMaxCueLineBytes = size_t{1} << 16;

Result<CueLines> CueLines::Open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return MakeError(ErrorCode::kIo, path, "",
                     std::string("cannot open the cues: ") + std::strerror(errno));
  }
  return CueLines(fd, path);
}

CueLines::CueLines(CueLines&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      pending_(std::move(other.pending_)),
      line_(other.line_) {}

CueLines::~CueLines() {
  if (fd_ >= 0) ::close(fd_);
}

Status CueLines::Parse(std::string_view line, std::vector<synthesis::Cue>& out) {
  ++line_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (Trim(line).empty()) return Status::Ok();
  Result<synthesis::Cue> cue = synthesis::ParseCueLine(line, line_, path_);
  if (!cue) return cue.error();
  out.push_back(std::move(*cue));
  return Status::Ok();
}

Status CueLines::Poll(std::vector<synthesis::Cue>& out, bool at_end) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0) {
      return MakeError(ErrorCode::kIo, path_, "",
                       std::string("reading the cues: ") + std::strerror(errno));
    }
    if (n == 0) break;  // No writer, or the end for now.
    pending_.append(buffer, static_cast<size_t>(n));
    size_t start = 0;
    for (size_t end; (end = pending_.find('\n', start)) != std::string::npos; start = end + 1) {
      HM_RETURN_IF_ERROR(Parse(std::string_view(pending_).substr(start, end - start), out));
    }
    pending_.erase(0, start);
    if (pending_.size() > kMaxCueLineBytes) {
      return MakeError(ErrorCode::kData, path_, "line " + std::to_string(line_ + 1),
                       "longer than " + std::to_string(kMaxCueLineBytes) + " bytes: no cue");
    }
  }
  if (at_end && !pending_.empty()) {
    const std::string last = std::move(pending_);
    pending_.clear();
    HM_RETURN_IF_ERROR(Parse(last, out));
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Cues over OSC.

namespace {

// Datagrams read by one Poll at most, so that a flood cannot hold up the audio.
constexpr int kMaxOscDatagramsPerPoll = 256;

Error OscUrlError(const std::string& url, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, "", "",
                   "--cues " + EscapeForTerminal(url) + ": " + message);
}

}  // namespace

bool OscCues::IsUrl(const std::string& text) { return ToLower(text.substr(0, 6)) == "osc://"; }

Result<OscCues> OscCues::Open(const std::string& url) {
  std::string rest = url.substr(6);
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  std::string host, port_text;
  if (!rest.empty() && rest.front() == '[') {  // [IPv6]:port
    const size_t close = rest.find(']');
    if (close == std::string::npos) return OscUrlError(url, "unclosed '[' in the host");
    host = rest.substr(1, close - 1);
    if (rest.compare(close + 1, 1, ":") != 0) return OscUrlError(url, "expected ':PORT' after ']'");
    port_text = rest.substr(close + 2);
  } else if (const size_t c = rest.rfind(':'); c != std::string::npos) {
    host = rest.substr(0, c);
    port_text = rest.substr(c + 1);
  }
  if (rest.find_first_of("/?#") != std::string::npos) {
    return OscUrlError(url, "a path or options are not supported (osc://HOST:PORT)");
  }
  if (port_text.empty()) return OscUrlError(url, "name the port (e.g. osc://127.0.0.1:9001)");
  const std::optional<long long> port = ParseInt(port_text);
  if (!port) return OscUrlError(url, "port '" + port_text + "' is not a number");
  if (*port < 0 || *port > 65535) {
    return OscUrlError(url, "port " + port_text + " out of range (0..65535)");
  }
  // No host named: this machine only.
  if (host.empty()) host = "127.0.0.1";

  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const int resolved = getaddrinfo(host.c_str(), std::to_string(*port).c_str(), &hints, &found);
  if (resolved != 0) {
    return OscUrlError(url, "cannot resolve host '" + host + "': " + gai_strerror(resolved));
  }
  int fd = -1;
  std::string failure = "no address";
  for (addrinfo* a = found; a && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      failure = std::strerror(errno);
      continue;
    }
    if (::bind(fd, a->ai_addr, a->ai_addrlen) != 0) {
      failure = std::strerror(errno);
      ::close(fd);
      fd = -1;
    }
  }
  freeaddrinfo(found);
  if (fd < 0) {
    return OscUrlError(url, "cannot listen on " + host + ":" + port_text + ": " + failure);
  }
  sockaddr_storage bound{};
  socklen_t bound_size = sizeof bound;
  char numeric[NI_MAXHOST] = "", service[NI_MAXSERV] = "";
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &bound_size) != 0 ||
      getnameinfo(reinterpret_cast<sockaddr*>(&bound), bound_size, numeric, sizeof numeric, service,
                  sizeof service, NI_NUMERICHOST | NI_NUMERICSERV) != 0) {
    ::close(fd);
    return OscUrlError(url, "cannot read the address bound");
  }
  const std::string shown = std::strchr(numeric, ':') ? "[" + std::string(numeric) + "]" : numeric;
  return OscCues(fd, "osc://" + shown + ":" + service);
}

OscCues::OscCues(OscCues&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), address_(std::move(other.address_)) {}

OscCues::~OscCues() {
  if (fd_ >= 0) ::close(fd_);
}

void OscCues::Poll(double now_s, std::vector<synthesis::Cue>& out, std::vector<Error>& rejected) {
  std::vector<char> buffer(65536);
  for (int i = 0; i < kMaxOscDatagramsPerPoll; ++i) {
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        rejected.push_back(MakeError(ErrorCode::kIo, address_, "",
                                     std::string("receiving: ") + std::strerror(errno)));
      }
      return;
    }
    if (static_cast<size_t>(n) > buffer.size()) {
      rejected.push_back(MakeError(ErrorCode::kData, address_, "",
                                   "a datagram of " + std::to_string(n) + " bytes: no cue"));
      continue;
    }
    Result<std::vector<synthesis::Cue>> cues = synthesis::ParseOscCues(
        std::string_view(buffer.data(), static_cast<size_t>(n)), now_s, address_);
    if (!cues) {
      rejected.push_back(cues.error());
      continue;
    }
    for (synthesis::Cue& c : *cues) out.push_back(std::move(c));
  }
}

}  // namespace headmotion::cli
