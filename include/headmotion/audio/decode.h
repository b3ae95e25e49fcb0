// headmotion audio: decoding any speech recording into one mono signal.
//
// The first pipeline stage. Files are decoded through libsndfile (WAV in 8/16/24/32-bit integer
// and 32/64-bit float including WAVE_FORMAT_EXTENSIBLE, FLAC, Ogg Vorbis and Opus, MP3, AIFF, ...),
// mixed to mono block by block while streaming, and optionally resampled with libsoxr in the same
// pass, so a long file is never held in memory twice.
//
//   audio::DecodeOptions options;            // keep the file's own rate
//   Result<audio::Signal> signal = audio::DecodeMono("speech.flac", options);
//   if (!signal) return signal.error();      // "speech.flac: not a recognised audio file ..."
//
// Samples are floats in [-1, 1] (full scale); non-finite samples are rejected, never passed on.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::audio {

struct AudioInfo {
  std::string path;
  std::string container;  // "WAV", "FLAC", "OGG", "MPEG", ... as libsndfile names it.
  std::string encoding;   // "16-bit PCM", "32-bit float", "Vorbis", ...
  int sample_rate = 0;    // Hz, as stored in the file.
  int channels = 0;
  int64_t frames = 0;  // Samples per channel.
  double duration_s() const {
    return sample_rate > 0 ? static_cast<double>(frames) / sample_rate : 0.0;
  }
};

// A mono signal. Sample i lies at time (i + 0.5) / sample_rate (the centre of its interval).
struct Signal {
  double sample_rate = 0.0;
  std::vector<float> samples;
  AudioInfo source;
  double duration_s() const {
    return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0.0;
  }
};

// Headerless PCM (what `arecord -t raw` or `ffmpeg -f s16le -` write): the layout that a file
// without a header cannot state. Little-endian, channels interleaved.
struct RawPcm {
  enum class Encoding { kS16le, kF32le };
  Encoding encoding = Encoding::kS16le;
  int sample_rate = 16000;  // Hz, 1 to 1 MHz.
  int channels = 1;         // 1 to 256.
};

struct DecodeOptions {
  // Resample to this rate (Hz) while decoding; 0 keeps the file's rate.
  double target_rate_hz = 0.0;
  // Frames decoded per block while streaming (memory use stays one block plus the output).
  int64_t block_frames = 1 << 16;
  // Set: the file is headerless PCM in this layout (its size must be a whole number of
  // frames); unset: the format is read from the file's header.
  std::optional<RawPcm> raw = std::nullopt;
};

// Reads the header only (with options.raw: checks the file's size against the layout).
Result<AudioInfo> Probe(const std::string& path, const DecodeOptions& options = {});

// A file decoded block by block: mixed to mono and optionally resampled, so that a recording
// of any length can be analysed with memory for one block (DecodeOptions::block_frames).
//
//   Result<MonoStream> stream = MonoStream::Open("talk.flac");
//   std::vector<float> block;
//   for (Result<bool> more = stream->Read(block); ...; )   // false at the end
class MonoStream {
 public:
  static Result<MonoStream> Open(const std::string& path, const DecodeOptions& options = {});
  // `bytes` must outlive the stream; `name` labels errors.
  static Result<MonoStream> OpenMemory(std::span<const uint8_t> bytes, const std::string& name,
                                       const DecodeOptions& options = {});
  MonoStream(MonoStream&&) noexcept;
  MonoStream& operator=(MonoStream&&) noexcept;
  ~MonoStream();

  // The file's header; after the end, `frames` holds the samples actually decoded.
  const AudioInfo& source() const;
  double sample_rate() const;  // Of the samples Read gives (the target rate when resampling).
  // Appends the next block's samples to `out` and returns true, or returns false once the
  // file is exhausted (the last true call flushes the resampler). Errors name the file: a
  // non-finite sample, a decoding failure, a file shorter than its header says, no samples.
  Result<bool> Read(std::vector<float>& out);

  // True when the samples are the file's own 16-bit integers: one channel of 16-bit PCM, not
  // resampled. Each sample Read gives is then exactly the integer / 32768.
  bool integers() const;
  // For a stream with integers(), before any read: moves to sample `frame` of the file
  // (libsndfile seeks PCM exactly), so that several streams of one file can read its parts.
  Status SeekIntegers(int64_t frame);
  // For a stream with integers(): reads up to `count` samples into out[0, count) and returns
  // how many it read (fewer only at the end of the file). A decoding failure is an error.
  Result<int64_t> ReadIntegersInto(int16_t* out, int64_t count);

 private:
  struct State;
  MonoStream();
  static Result<MonoStream> Start(std::unique_ptr<State> state, const DecodeOptions& options);
  std::unique_ptr<State> state_;
};

// Decodes, mixes channels to mono (mean of channels) and optionally resamples.
Result<Signal> DecodeMono(const std::string& path, const DecodeOptions& options = {});

// Same as DecodeMono for an in-memory file image (used by the fuzz target); `name` labels errors.
Result<Signal> DecodeMonoFromMemory(std::span<const uint8_t> bytes, const std::string& name,
                                    const DecodeOptions& options = {});

// Resamples with libsoxr (high quality, linear phase).
Result<Signal> Resample(const Signal& signal, double target_rate_hz);

// Mixes interleaved frames of `channels` channels to mono exactly as decoding a file does: per
// frame, the channels summed in order and scaled by 1 / channels (one channel is copied).
// `mono` receives interleaved.size() / channels samples. Requires channels >= 1 and a whole
// number of frames.
void MixToMono(std::span<const float> interleaved, int channels, std::span<float> mono);

// A signal from samples a program holds (an embedding application's buffer, a NumPy array),
// checked as a decoded file is: 1 to 256 channels, a sample rate above 0 and at most 1 MHz,
// at least one frame, a whole number of frames, and every mixed sample finite (the error
// names the first that is not, with its time). The frames are mixed to mono by MixToMono, so
// a file's decoded samples give the signal DecodeMono gives for it. `name` labels errors and
// becomes source.path (may be empty).
Result<Signal> SignalFromSamples(std::span<const float> interleaved, int channels,
                                 double sample_rate, const std::string& name = "");

}  // namespace headmotion::audio
