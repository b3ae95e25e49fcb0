#include "headmotion/audio/decode.h"

#include <sndfile.h>
#include <soxr.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/large_buffer.h"
#include "headmotion/core/child_process.h"
#include "headmotion/core/file_safety.h"
#include "headmotion/core/system_library.h"
#include "headmotion/core/text.h"

namespace headmotion::audio {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxChannels = 256;
constexpr int kMaxSampleRate = 1'000'000;

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

// libsoxr, opened when a recording is first resampled (core/system_library.h: not at
// start-up, where it and its OpenMP runtime cost every command's start).
#define HEADMOTION_SOXR_FUNCTIONS(X) \
  X(soxr_create)                     \
  X(soxr_delete) X(soxr_io_spec) X(soxr_process) X(soxr_quality_spec) X(soxr_runtime_spec)

struct SoxrLibrary {
  HEADMOTION_SOXR_FUNCTIONS(HEADMOTION_FUNCTION_SLOT)
};

HEADMOTION_DEFINE_LIBRARY_LOADER(SoxrLoaded, SoxrLibrary, HEADMOTION_SOXR_SONAME,
                                 HEADMOTION_SOXR_PACKAGE, HEADMOTION_SOXR_FUNCTIONS)

// After SoxrLoaded() succeeded (StreamResampler::Create checks).
const SoxrLibrary& Soxr() { return headmotion::internal::FunctionsOrExit(SoxrLoaded()); }

struct SoxrDeleter {
  void operator()(soxr* s) const { Soxr().soxr_delete(s); }
};
using SoxrPtr = std::unique_ptr<soxr, SoxrDeleter>;

std::string FormatInfoName(int format) {
  SF_FORMAT_INFO info{};
  info.format = format;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof info) != 0 || !info.name) {
    return "unknown";
  }
  return info.name;
}

Error AudioError(ErrorCode code, const std::string& name, const std::string& message) {
  return MakeError(code, name, "", message);
}

// One frame of interleaved channels mixed to mono (MixToMono); `scale` is 1 / channels.
float MixFrame(const float* frame, int channels, float scale) {
  float sum = 0.0f;
  for (int c = 0; c < channels; ++c) sum += frame[c];
  return channels == 1 ? sum : sum * scale;
}

Error NotFiniteError(const std::string& name, int64_t index, double sample_rate) {
  const double t = static_cast<double>(index) / sample_rate;
  return AudioError(ErrorCode::kData, name,
                    "sample " + std::to_string(index) + " (at " + std::to_string(t) +
                        " s) is not a finite number (NaN or infinity)");
}

// 16-bit samples as libsndfile's normalised floats: v / 32768, which float holds exactly.
void Pcm16ToFloat(const int16_t* in, size_t count, float* out) {
  constexpr float kScale = 1.0f / 32768.0f;
  for (size_t i = 0; i < count; ++i) out[i] = static_cast<float>(in[i]) * kScale;
}

// The index of the first NaN or infinity in x[0, n), or n: the exponent bits of each block
// are tested without a branch per sample, and a block that holds one is searched.
int64_t FirstNotFinite(const float* x, int64_t n) {
  constexpr int64_t kBlock = 256;
  constexpr uint32_t kExponent = 0x7f800000u;
  for (int64_t from = 0; from < n; from += kBlock) {
    const int64_t to = std::min(n, from + kBlock);
    uint32_t any = 0;
    for (int64_t i = from; i < to; ++i) {
      uint32_t bits = 0;
      std::memcpy(&bits, x + i, sizeof bits);
      any |= static_cast<uint32_t>((bits & kExponent) == kExponent);
    }
    if (any == 0) continue;
    for (int64_t i = from; i < to; ++i) {
      if (!std::isfinite(x[i])) return i;
    }
  }
  return n;
}

// Streams resampled output into `out`.
class StreamResampler {
 public:
  static Result<StreamResampler> Create(double in_rate, double out_rate) {
    HM_RETURN_IF_ERROR(SoxrLoaded().status);
    soxr_error_t error = nullptr;
    soxr_io_spec_t io = Soxr().soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
    soxr_quality_spec_t quality = Soxr().soxr_quality_spec(SOXR_HQ, 0);
    soxr_runtime_spec_t runtime = Soxr().soxr_runtime_spec(1);
    soxr_t s = Soxr().soxr_create(in_rate, out_rate, 1, &error, &io, &quality, &runtime);
    if (error || !s) {
      return MakeError(ErrorCode::kInternal,
                       std::string("resampler failed to start: ") + (error ? error : "unknown"));
    }
    StreamResampler r;
    r.soxr_.reset(s);
    r.ratio_ = out_rate / in_rate;
    return r;
  }

  Status Push(const float* in, size_t count, std::vector<float>& out) {
    size_t capacity = static_cast<size_t>(std::ceil(static_cast<double>(count) * ratio_)) + 256;
    size_t offset = out.size();
    out.resize(offset + capacity);
    size_t done_in = 0, done_out = 0;
    soxr_error_t error = Soxr().soxr_process(soxr_.get(), in, count, &done_in, out.data() + offset,
                                             capacity, &done_out);
    out.resize(offset + done_out);
    if (error) return MakeError(ErrorCode::kInternal, std::string("resampler: ") + error);
    return Status::Ok();
  }

  Status Flush(std::vector<float>& out) {
    while (true) {
      size_t offset = out.size();
      out.resize(offset + 4096);
      size_t done_out = 0;
      soxr_error_t error = Soxr().soxr_process(soxr_.get(), nullptr, 0, nullptr,
                                               out.data() + offset, 4096, &done_out);
      out.resize(offset + done_out);
      if (error) return MakeError(ErrorCode::kInternal, std::string("resampler: ") + error);
      if (done_out == 0) return Status::Ok();
    }
  }

 private:
  SoxrPtr soxr_;
  double ratio_ = 1.0;
};

Status CheckInfo(const SF_INFO& info, const std::string& name) {
  if (info.channels < 1 || info.channels > kMaxChannels) {
    return AudioError(ErrorCode::kFormat, name,
                      "unsupported channel count " + std::to_string(info.channels));
  }
  if (info.samplerate < 1 || info.samplerate > kMaxSampleRate) {
    return AudioError(ErrorCode::kFormat, name,
                      "implausible sample rate " + std::to_string(info.samplerate) + " Hz");
  }
  if (info.frames <= 0) return AudioError(ErrorCode::kData, name, "contains no audio samples");
  return Status::Ok();
}

AudioInfo MakeInfo(const SF_INFO& info, const std::string& name) {
  AudioInfo a;
  a.path = name;
  a.container = FormatInfoName(info.format & SF_FORMAT_TYPEMASK);
  a.encoding = FormatInfoName(info.format & SF_FORMAT_SUBMASK);
  a.sample_rate = info.samplerate;
  a.channels = info.channels;
  a.frames = info.frames;
  return a;
}

// libsndfile accepts some files whose header claims more data than the file holds and
// silently shortens them; its log says so. Such a file is reported, not half-read.
Status CheckLog(SNDFILE* file, const std::string& name) {
  char log[4096] = {};
  sf_command(file, SFC_GET_LOG_INFO, log, sizeof log);
  static const char* kLies[] = {"should be", "is larger than file", "*** Chunk size"};
  std::string text(log);
  for (const char* marker : kLies) {
    auto at = text.find(marker);
    if (at == std::string::npos) continue;
    auto line_start = text.rfind('\n', at);
    line_start = line_start == std::string::npos ? 0 : line_start + 1;
    auto line_end = text.find('\n', at);
    std::string line(Trim(text.substr(line_start, line_end - line_start)));
    return AudioError(ErrorCode::kFormat, name,
                      "header sizes do not match the file (libsndfile: " + line + ")");
  }
  return Status::Ok();
}

struct MemoryFile {
  std::span<const uint8_t> bytes;
  sf_count_t position = 0;
};

sf_count_t MemLength(void* user) {
  return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes.size());
}
sf_count_t MemSeek(sf_count_t offset, int whence, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  sf_count_t size = static_cast<sf_count_t>(m->bytes.size());
  sf_count_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->position : size;
  sf_count_t target = base + offset;
  if (target < 0) return -1;
  m->position = std::min(target, size);
  return m->position;
}
sf_count_t MemRead(void* ptr, sf_count_t count, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  sf_count_t size = static_cast<sf_count_t>(m->bytes.size());
  sf_count_t n = std::max<sf_count_t>(0, std::min(count, size - m->position));
  if (n > 0) std::memcpy(ptr, m->bytes.data() + m->position, static_cast<size_t>(n));
  m->position += n;
  return n;
}
sf_count_t MemWrite(const void*, sf_count_t, void*) { return 0; }
sf_count_t MemTell(void* user) { return static_cast<MemoryFile*>(user)->position; }

Status CheckPath(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return AudioError(ErrorCode::kNotFound, path, "no such file");
  if (fs::is_directory(path, ec)) {
    return AudioError(ErrorCode::kInvalidArgument, path, "is a directory, not an audio file");
  }
  return Status::Ok();
}

// libsndfile's description of headerless PCM; fails on a layout out of range or a file
// that ends inside a frame.
Status DescribeRawPcm(const std::string& path, uint64_t size, const RawPcm& raw, SF_INFO& info) {
  const bool f32 = raw.encoding == RawPcm::Encoding::kF32le;
  const char* name = f32 ? "raw 32-bit float PCM" : "raw 16-bit PCM";
  if (raw.channels < 1 || raw.channels > kMaxChannels) {
    return AudioError(
        ErrorCode::kInvalidArgument, path,
        std::string(name) + ": unsupported channel count " + std::to_string(raw.channels));
  }
  if (raw.sample_rate < 1 || raw.sample_rate > kMaxSampleRate) {
    return AudioError(
        ErrorCode::kInvalidArgument, path,
        std::string(name) + ": implausible sample rate " + std::to_string(raw.sample_rate) + " Hz");
  }
  const uint64_t frame_bytes = static_cast<uint64_t>(f32 ? 4 : 2) * raw.channels;
  if (size % frame_bytes != 0) {
    return AudioError(ErrorCode::kFormat, path,
                      std::string(name) + ": " + std::to_string(size) +
                          " bytes are not a whole number of " + std::to_string(frame_bytes) +
                          "-byte frames (another encoding, or a cut stream?)");
  }
  info.samplerate = raw.sample_rate;
  info.channels = raw.channels;
  info.format = SF_FORMAT_RAW | SF_ENDIAN_LITTLE | (f32 ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
  return Status::Ok();
}

// The first audio stream of a file libsndfile cannot read, decoded by the ffmpeg program (a
// child process, never linked) into a temporary 32-bit float WAV (RF64 beyond 4 GiB) that is
// opened and removed at once. kUnsupported when ffmpeg is missing or cannot read the file
// either (the caller then reports libsndfile's reason); kNotFound for a file whose streams
// ffmpeg reads but that holds no audio (a silent video).
Result<SndfilePtr> OpenThroughFfmpeg(const std::string& path, SF_INFO& info) {
  Result<std::string> ffmpeg = FindProgram("ffmpeg");
  if (!ffmpeg) return MakeError(ErrorCode::kUnsupported, "no ffmpeg");
  const char* tmpdir = std::getenv("TMPDIR");
  std::string pattern =
      std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/headmotion-audio-XXXXXX";
  int fd = mkstemp(pattern.data());
  if (fd < 0)
    return AudioError(ErrorCode::kIo, path, std::string("temporary file: ") + std::strerror(errno));
  close(fd);
  RemoveOnInterrupt remove(pattern);
  Result<CapturedRun> run =
      RunCapture({*ffmpeg,
                  {"-nostdin", "-v", "error", "-y", "-i", path, "-map", "0:a:0", "-vn", "-c:a",
                   "pcm_f32le", "-rf64", "auto", "-f", "wav", pattern}},
                 1 << 20);
  SNDFILE* f = nullptr;
  if (run && run->outcome.exit_code == 0) f = sf_open(pattern.c_str(), SFM_READ, &info);
  std::remove(pattern.c_str());
  remove.Release();
  if (!run) return run.error().InFile(path);
  if (run->outcome.exit_code != 0) {
    const std::string why = run->outcome.LastErrorLine();
    if (run->outcome.error_output.find("matches no streams") != std::string::npos) {
      return MakeError(ErrorCode::kNotFound, "no audio stream");
    }
    return MakeError(ErrorCode::kUnsupported, "ffmpeg: " + why);
  }
  if (!f) return AudioError(ErrorCode::kFormat, path, "ffmpeg's decoded audio is unreadable");
  return SndfilePtr(f);
}

Result<SndfilePtr> OpenFile(const std::string& path, SF_INFO& info,
                            const std::optional<RawPcm>& raw) {
  HM_RETURN_IF_ERROR(CheckPath(path));
  info = SF_INFO{};
  if (raw) {
    std::error_code ec;
    const uint64_t size = fs::file_size(path, ec);
    HM_RETURN_IF_ERROR(DescribeRawPcm(path, ec ? 0 : size, *raw, info));
  }
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) {
    std::string why = sf_strerror(nullptr);
    if (!raw) {
      // A video, or a codec libsndfile lacks (AAC, ...): ffmpeg extracts the first audio stream.
      Result<SndfilePtr> extracted = OpenThroughFfmpeg(path, info);
      if (extracted) return extracted;
      if (extracted.error().code == ErrorCode::kNotFound) {
        return AudioError(ErrorCode::kFormat, path,
                          "not a readable audio file: ffmpeg reads it but finds no audio stream "
                          "(a video without sound?)");
      }
      if (extracted.error().code != ErrorCode::kUnsupported) return extracted;
    }
    return AudioError(ErrorCode::kFormat, path, "not a readable audio file (" + why + ")");
  }
  return SndfilePtr(f);
}

}  // namespace

struct MonoStream::State {
  SndfilePtr file;
  SF_INFO info{};
  MemoryFile memory;  // Backs `file` when opened from memory.
  AudioInfo source;
  double rate = 0.0;
  std::optional<StreamResampler> resampler;
  std::vector<float> interleaved;
  std::vector<int16_t> pcm16;  // 16-bit PCM is read as integers into this, then converted.
  std::vector<float> mono;
  int64_t block = 0;
  int64_t total = 0;
  bool done = false;
};

MonoStream::MonoStream() = default;
MonoStream::MonoStream(MonoStream&&) noexcept = default;
MonoStream& MonoStream::operator=(MonoStream&&) noexcept = default;
MonoStream::~MonoStream() = default;

const AudioInfo& MonoStream::source() const { return state_->source; }
double MonoStream::sample_rate() const { return state_->rate; }

Result<MonoStream> MonoStream::Start(std::unique_ptr<State> state, const DecodeOptions& options) {
  const std::string& name = state->source.path;
  HM_RETURN_IF_ERROR(CheckLog(state->file.get(), name));
  HM_RETURN_IF_ERROR(CheckInfo(state->info, name));
  if (options.target_rate_hz < 0.0 || !std::isfinite(options.target_rate_hz)) {
    return MakeError(ErrorCode::kInvalidArgument, "target sample rate must be >= 0");
  }
  state->source = MakeInfo(state->info, name);
  const bool resample =
      options.target_rate_hz > 0.0 && options.target_rate_hz != state->info.samplerate;
  state->rate = resample ? options.target_rate_hz : state->info.samplerate;
  if (resample) {
    auto r = StreamResampler::Create(state->info.samplerate, options.target_rate_hz);
    if (!r) return r.error();
    state->resampler.emplace(std::move(*r));
  }
  state->block = std::max<int64_t>(options.block_frames, 1);
  state->interleaved.resize(static_cast<size_t>(state->block * state->info.channels));
  if ((state->info.format & SF_FORMAT_SUBMASK) == SF_FORMAT_PCM_16) {
    state->pcm16.resize(state->interleaved.size());
  }
  if (state->info.channels > 1) state->mono.resize(static_cast<size_t>(state->block));
  MonoStream stream;
  stream.state_ = std::move(state);
  return stream;
}

Result<MonoStream> MonoStream::Open(const std::string& path, const DecodeOptions& options) {
  auto state = std::make_unique<State>();
  auto file = OpenFile(path, state->info, options.raw);
  if (!file) return file.error();
  state->file = std::move(*file);
  state->source.path = path;
  return Start(std::move(state), options);
}

Result<MonoStream> MonoStream::OpenMemory(std::span<const uint8_t> bytes, const std::string& name,
                                          const DecodeOptions& options) {
  auto state = std::make_unique<State>();
  state->memory = MemoryFile{bytes, 0};
  if (options.raw)
    HM_RETURN_IF_ERROR(DescribeRawPcm(name, bytes.size(), *options.raw, state->info));
  SF_VIRTUAL_IO io{MemLength, MemSeek, MemRead, MemWrite, MemTell};
  SNDFILE* f = sf_open_virtual(&io, SFM_READ, &state->info, &state->memory);
  if (!f) {
    std::string why = sf_strerror(nullptr);
    return AudioError(ErrorCode::kFormat, name, "not a readable audio file (" + why + ")");
  }
  state->file.reset(f);
  state->source.path = name;
  return Start(std::move(state), options);
}

Result<bool> MonoStream::Read(std::vector<float>& out) {
  State& s = *state_;
  if (s.done) return false;
  const std::string& name = s.source.path;
  const int channels = s.info.channels;
  // 16-bit PCM: the integers, converted here to the floats libsndfile gives (v / 32768, exact),
  // which are finite; other encodings as libsndfile's floats.
  const bool pcm16 = !s.pcm16.empty();
  const sf_count_t got = pcm16 ? sf_readf_short(s.file.get(), s.pcm16.data(), s.block)
                               : sf_readf_float(s.file.get(), s.interleaved.data(), s.block);
  if (got > 0) {
    if (pcm16)
      Pcm16ToFloat(s.pcm16.data(), static_cast<size_t>(got * channels), s.interleaved.data());
    // One channel is its own mix: the block read is the mono block.
    const float* mono = s.interleaved.data();
    if (channels == 1) {
      if (const int64_t bad = pcm16 ? got : FirstNotFinite(mono, got); bad < got) {
        return NotFiniteError(name, s.total + bad, s.info.samplerate);
      }
    } else {
      const float scale = 1.0f / static_cast<float>(channels);
      for (sf_count_t i = 0; i < got; ++i) {
        const float v = MixFrame(s.interleaved.data() + i * channels, channels, scale);
        if (!std::isfinite(v)) return NotFiniteError(name, s.total + i, s.info.samplerate);
        s.mono[static_cast<size_t>(i)] = v;
      }
      mono = s.mono.data();
    }
    if (s.resampler) {
      HM_RETURN_IF_ERROR(s.resampler->Push(mono, static_cast<size_t>(got), out));
    } else {
      out.insert(out.end(), mono, mono + got);
    }
    s.total += got;
    return true;
  }
  // The end: report a decoding failure or a short file rather than return part of it.
  s.done = true;
  if (int err = sf_error(s.file.get()); err != SF_ERR_NO_ERROR) {
    return AudioError(ErrorCode::kFormat, name,
                      std::string("decoding failed: ") + sf_error_number(err));
  }
  if (s.total == 0) return AudioError(ErrorCode::kData, name, "contains no audio samples");
  if (s.total < s.info.frames) {
    return AudioError(ErrorCode::kFormat, name,
                      "truncated: the header declares " + std::to_string(s.info.frames) +
                          " samples but only " + std::to_string(s.total) + " could be decoded");
  }
  if (s.resampler) HM_RETURN_IF_ERROR(s.resampler->Flush(out));
  s.source.frames = s.total;
  return true;
}

bool MonoStream::integers() const {
  const State& s = *state_;
  return !s.pcm16.empty() && s.info.channels == 1 && !s.resampler;
}

Status MonoStream::SeekIntegers(int64_t frame) {
  HM_ASSERT(integers());
  State& s = *state_;
  HM_ASSERT(s.total == 0 && !s.done);
  if (frame < 0 || frame > s.info.frames ||
      sf_seek(s.file.get(), static_cast<sf_count_t>(frame), SEEK_SET) != frame) {
    return AudioError(ErrorCode::kFormat, s.source.path,
                      "cannot seek to sample " + std::to_string(frame));
  }
  return Status::Ok();
}

Result<int64_t> MonoStream::ReadIntegersInto(int16_t* out, int64_t count) {
  HM_ASSERT(integers());
  State& s = *state_;
  int64_t done = 0;
  while (done < count) {
    const sf_count_t got = sf_readf_short(s.file.get(), out + done,
                                          static_cast<sf_count_t>(std::min(count - done, s.block)));
    if (got <= 0) break;
    done += got;
  }
  s.total += done;
  if (int err = sf_error(s.file.get()); err != SF_ERR_NO_ERROR) {
    return AudioError(ErrorCode::kFormat, s.source.path,
                      std::string("decoding failed: ") + sf_error_number(err));
  }
  return done;
}

Result<AudioInfo> Probe(const std::string& path, const DecodeOptions& options) {
  SF_INFO info{};
  auto file = OpenFile(path, info, options.raw);
  if (!file) return file.error();
  HM_RETURN_IF_ERROR(CheckInfo(info, path));
  return MakeInfo(info, path);
}

namespace {

// Reads a whole stream into one signal.
Result<Signal> DecodeAll(MonoStream stream, uint64_t byte_size) {
  Signal signal;
  signal.sample_rate = stream.sample_rate();
  // The header's frame count is only a hint: never reserve more than the bytes could hold
  // at any plausible compression.
  const AudioInfo& info = stream.source();
  auto hint = std::min<uint64_t>(static_cast<uint64_t>(info.frames), byte_size * 16 + 1024);
  hint = static_cast<uint64_t>(static_cast<double>(hint) * signal.sample_rate / info.sample_rate) +
         1024;
  headmotion::internal::ReserveLarge(signal.samples, static_cast<size_t>(hint));
  while (true) {
    Result<bool> more = stream.Read(signal.samples);
    if (!more) return more.error();
    if (!*more) break;
  }
  signal.source = stream.source();
  return signal;
}

}  // namespace

Result<Signal> DecodeMono(const std::string& path, const DecodeOptions& options) {
  Result<MonoStream> stream = MonoStream::Open(path, options);
  if (!stream) return stream.error();
  std::error_code ec;
  uint64_t size = fs::file_size(path, ec);
  if (ec) size = 0;
  return DecodeAll(std::move(*stream), size);
}

Result<Signal> DecodeMonoFromMemory(std::span<const uint8_t> bytes, const std::string& name,
                                    const DecodeOptions& options) {
  Result<MonoStream> stream = MonoStream::OpenMemory(bytes, name, options);
  if (!stream) return stream.error();
  return DecodeAll(std::move(*stream), bytes.size());
}

void MixToMono(std::span<const float> interleaved, int channels, std::span<float> mono) {
  HM_ASSERT(channels >= 1 && interleaved.size() % static_cast<size_t>(channels) == 0);
  const size_t frames = interleaved.size() / static_cast<size_t>(channels);
  HM_ASSERT(mono.size() == frames);
  const float scale = 1.0f / static_cast<float>(channels);
  for (size_t i = 0; i < frames; ++i) {
    mono[i] = MixFrame(interleaved.data() + i * static_cast<size_t>(channels), channels, scale);
  }
}

Result<Signal> SignalFromSamples(std::span<const float> interleaved, int channels,
                                 double sample_rate, const std::string& name) {
  if (channels < 1 || channels > kMaxChannels) {
    return MakeError(ErrorCode::kInvalidArgument, name, "",
                     "unsupported channel count " + std::to_string(channels) + " (1 to " +
                         std::to_string(kMaxChannels) + ")");
  }
  if (!(sample_rate > 0.0) || !(sample_rate <= kMaxSampleRate)) {
    return MakeError(ErrorCode::kInvalidArgument, name, "",
                     "implausible sample rate " + FormatDouble(sample_rate, 6) +
                         " Hz (above 0, at most " + std::to_string(kMaxSampleRate) + ")");
  }
  if (interleaved.size() % static_cast<size_t>(channels) != 0) {
    return MakeError(ErrorCode::kInvalidArgument, name, "",
                     std::to_string(interleaved.size()) + " samples are not a whole number of " +
                         std::to_string(channels) + "-channel frames");
  }
  if (interleaved.empty()) return AudioError(ErrorCode::kData, name, "contains no audio samples");
  Signal signal;
  signal.sample_rate = sample_rate;
  headmotion::internal::ReserveLarge(signal.samples,
                                     interleaved.size() / static_cast<size_t>(channels));
  signal.samples.resize(interleaved.size() / static_cast<size_t>(channels));
  MixToMono(interleaved, channels, signal.samples);
  for (size_t i = 0; i < signal.samples.size(); ++i) {
    if (!std::isfinite(signal.samples[i])) {
      return NotFiniteError(name, static_cast<int64_t>(i), sample_rate);
    }
  }
  signal.source.path = name;
  signal.source.container = "memory";
  signal.source.encoding = "32-bit float";
  signal.source.sample_rate = static_cast<int>(std::lround(sample_rate));
  signal.source.channels = channels;
  signal.source.frames = static_cast<int64_t>(signal.samples.size());
  return signal;
}

Result<Signal> Resample(const Signal& signal, double target_rate_hz) {
  if (!(target_rate_hz > 0.0) || !std::isfinite(target_rate_hz)) {
    return MakeError(ErrorCode::kInvalidArgument, "target sample rate must be positive");
  }
  Signal out;
  out.source = signal.source;
  out.sample_rate = target_rate_hz;
  if (target_rate_hz == signal.sample_rate) {
    out.samples = signal.samples;
    return out;
  }
  auto r = StreamResampler::Create(signal.sample_rate, target_rate_hz);
  if (!r) return r.error();
  out.samples.reserve(static_cast<size_t>(static_cast<double>(signal.samples.size()) *
                                          target_rate_hz / signal.sample_rate) +
                      1024);
  HM_RETURN_IF_ERROR(r->Push(signal.samples.data(), signal.samples.size(), out.samples));
  HM_RETURN_IF_ERROR(r->Flush(out.samples));
  return out;
}

}  // namespace headmotion::audio
