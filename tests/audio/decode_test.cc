#include "headmotion/audio/decode.h"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <utility>

#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion::audio {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteAudio;
using testing::WriteFile;

std::vector<float> Tone(double freq, double fs, double seconds, double amplitude = 0.5) {
  std::vector<float> x(static_cast<size_t>(fs * seconds));
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = static_cast<float>(amplitude * std::sin(2 * std::numbers::pi * freq * i / fs));
  }
  return x;
}

struct FormatCase {
  const char* name;
  int format;
  double tolerance;  // Max abs error against the written samples.
  bool lossy;
};

class DecodeFormatTest : public ::testing::TestWithParam<FormatCase> {};

TEST_P(DecodeFormatTest, DecodesWhatLibsndfileWrote) {
  const FormatCase& c = GetParam();
  auto path = (TempDir() / (std::string("tone.") + c.name)).string();
  std::vector<float> tone = Tone(220.0, 16000, 1.0);
  if (!WriteAudio(path, tone, 16000, 1, c.format))
    GTEST_SKIP() << "libsndfile cannot write " << c.name;
  auto signal = DecodeMono(path);
  ASSERT_TRUE(signal.ok()) << signal.error().ToString();
  EXPECT_EQ(signal->sample_rate, 16000);
  EXPECT_EQ(signal->source.channels, 1);
  if (c.lossy) {
    // Codecs add delay and padding: compare the tone's energy and length instead.
    EXPECT_NEAR(signal->duration_s(), 1.0, 0.1);
    double power = 0;
    for (float v : signal->samples) power += v * v;
    power /= static_cast<double>(signal->samples.size());
    EXPECT_NEAR(power, 0.125, 0.03);
  } else {
    ASSERT_EQ(signal->samples.size(), tone.size());
    double max_error = 0;
    for (size_t i = 0; i < tone.size(); ++i) {
      max_error = std::max(max_error, static_cast<double>(std::abs(signal->samples[i] - tone[i])));
    }
    EXPECT_LE(max_error, c.tolerance);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Formats, DecodeFormatTest,
    ::testing::Values(FormatCase{"u8.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_U8, 1.0 / 64, false},
                      FormatCase{"s16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 1e-4, false},
                      FormatCase{"s24.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 1e-6, false},
                      FormatCase{"s32.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_32, 1e-7, false},
                      FormatCase{"f32.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 0.0, false},
                      FormatCase{"f64.wav", SF_FORMAT_WAV | SF_FORMAT_DOUBLE, 1e-7, false},
                      FormatCase{"ext.wav", SF_FORMAT_WAVEX | SF_FORMAT_FLOAT, 0.0, false},
                      FormatCase{"s16.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 1e-4, false},
                      FormatCase{"s16.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_16, 1e-4, false},
                      FormatCase{"vorbis.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 0, true},
                      FormatCase{"opus.opus", SF_FORMAT_OGG | SF_FORMAT_OPUS, 0, true},
                      FormatCase{"mp3.mp3", SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III, 0, true}),
    [](const ::testing::TestParamInfo<FormatCase>& info) {
      std::string n = info.param.name;
      for (char& ch : n) {
        if (ch == '.') ch = '_';
      }
      return n;
    });

// Headerless PCM (DecodeOptions::raw) decodes to the samples of the same data in a WAV file;
// a size that ends inside a frame and an impossible layout are refused, naming the file.
TEST(DecodeTest, RawPcmDecodesAsTheSameSamplesInAWav) {
  const fs::path dir = TempDir();
  std::vector<int16_t> s16(4000);
  std::vector<float> f32(4000);
  for (size_t i = 0; i < s16.size(); ++i) {
    f32[i] = 0.5F * static_cast<float>(std::sin(0.05 * static_cast<double>(i)));
    s16[i] = static_cast<int16_t>(std::lround(f32[i] * 32767.0F));
  }
  WriteFile(dir / "s16.raw", std::string(reinterpret_cast<const char*>(s16.data()), 8000));
  WriteFile(dir / "f32.raw", std::string(reinterpret_cast<const char*>(f32.data()), 16000));
  SF_INFO wav_info{};
  wav_info.samplerate = 8000;
  wav_info.channels = 1;
  wav_info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* wav = sf_open((dir / "s16.wav").string().c_str(), SFM_WRITE, &wav_info);
  ASSERT_NE(wav, nullptr);
  ASSERT_EQ(sf_writef_short(wav, s16.data(), 4000), 4000);
  sf_close(wav);
  ASSERT_TRUE(
      WriteAudio((dir / "f32.wav").string(), f32, 8000, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
  for (const auto& [name, encoding] :
       {std::pair{"s16", RawPcm::Encoding::kS16le}, std::pair{"f32", RawPcm::Encoding::kF32le}}) {
    DecodeOptions raw;
    raw.raw = RawPcm{.encoding = encoding, .sample_rate = 8000, .channels = 1};
    const std::string path = (dir / (std::string(name) + ".raw")).string();
    Result<AudioInfo> info = Probe(path, raw);
    ASSERT_TRUE(info.ok()) << info.error().ToString();
    EXPECT_EQ(info->sample_rate, 8000);
    EXPECT_EQ(info->frames, 4000);
    EXPECT_EQ(info->container.rfind("RAW", 0), 0u) << info->container;
    Result<Signal> got = DecodeMono(path, raw);
    ASSERT_TRUE(got.ok()) << got.error().ToString();
    Result<Signal> want = DecodeMono((dir / (std::string(name) + ".wav")).string());
    ASSERT_TRUE(want.ok()) << want.error().ToString();
    EXPECT_EQ(got->samples, want->samples) << name;
    // Two channels of the same bytes: half the frames, each the mean of a pair.
    raw.raw->channels = 2;
    Result<Signal> stereo = DecodeMono(path, raw);
    ASSERT_TRUE(stereo.ok()) << stereo.error().ToString();
    EXPECT_EQ(stereo->samples.size(), 2000u);
    EXPECT_FLOAT_EQ(stereo->samples[10], 0.5F * (want->samples[20] + want->samples[21]));
  }
  WriteFile(dir / "odd.raw", std::string(4001, '\0'));
  DecodeOptions raw;
  raw.raw = RawPcm{.encoding = RawPcm::Encoding::kS16le, .sample_rate = 8000, .channels = 1};
  Result<AudioInfo> odd = Probe((dir / "odd.raw").string(), raw);
  ASSERT_FALSE(odd.ok());
  EXPECT_NE(odd.error().ToString().find("odd.raw"), std::string::npos);
  EXPECT_NE(odd.error().ToString().find("4001 bytes are not a whole number of 2-byte frames"),
            std::string::npos)
      << odd.error().ToString();
  raw.raw->sample_rate = 0;
  Result<Signal> no_rate = DecodeMono((dir / "s16.raw").string(), raw);
  ASSERT_FALSE(no_rate.ok());
  EXPECT_NE(no_rate.error().ToString().find("sample rate"), std::string::npos);
  raw.raw->sample_rate = 8000;
  raw.raw->channels = 0;
  EXPECT_FALSE(DecodeMono((dir / "s16.raw").string(), raw).ok());
  // The same from memory.
  const std::string bytes = ReadFile(dir / "s16.raw");
  raw.raw->channels = 1;
  Result<Signal> memory = DecodeMonoFromMemory(
      std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), "memory", raw);
  ASSERT_TRUE(memory.ok()) << memory.error().ToString();
  EXPECT_EQ(memory->samples.size(), 4000u);
}

TEST(DecodeTest, MixesChannelsToMono) {
  auto path = (TempDir() / "stereo.wav").string();
  std::vector<float> left = Tone(200, 8000, 0.5, 0.4), interleaved;
  for (float v : left) {
    interleaved.push_back(v);
    interleaved.push_back(-0.5f * v);
  }
  ASSERT_TRUE(WriteAudio(path, interleaved, 8000, 2, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
  auto signal = DecodeMono(path);
  ASSERT_TRUE(signal.ok());
  EXPECT_EQ(signal->source.channels, 2);
  ASSERT_EQ(signal->samples.size(), left.size());
  for (size_t i = 0; i < left.size(); i += 97)
    EXPECT_NEAR(signal->samples[i], 0.25f * left[i], 1e-6);
}

// libsndfile's own float reading of a file, mixed to mono as MixFrame does.
std::vector<float> LibsndfileMono(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) return {};
  std::vector<float> interleaved(static_cast<size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_float(f, interleaved.data(), info.frames);
  sf_close(f);
  std::vector<float> mono(static_cast<size_t>(got));
  const float scale = 1.0f / static_cast<float>(info.channels);
  for (size_t i = 0; i < mono.size(); ++i) {
    float sum = 0.0f;
    for (int c = 0; c < info.channels; ++c) sum += interleaved[i * info.channels + c];
    mono[i] = info.channels == 1 ? sum : sum * scale;
  }
  return mono;
}

// Writes 16-bit samples as they are (libsndfile's float writing scales by 32767).
bool WritePcm16(const std::string& path, const std::vector<int16_t>& interleaved, int channels,
                int format) {
  SF_INFO info{};
  info.samplerate = 16000;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (!f) return false;
  const auto frames = static_cast<sf_count_t>(interleaved.size()) / channels;
  const bool written = sf_writef_short(f, interleaved.data(), frames) == frames;
  return sf_close(f) == 0 && written;
}

TEST(DecodeTest, Pcm16DecodesAsLibsndfilesFloatsBitForBit) {
  // 16-bit PCM is read as integers and converted by the decoder: the same floats as
  // libsndfile's float reading, the extremes of the range included.
  const auto dir = TempDir();
  std::vector<int16_t> x;
  for (float v : Tone(230, 16000, 0.7, 0.9)) x.push_back(static_cast<int16_t>(v * 32767.0f));
  x[10] = -32768;
  x[11] = 32767;
  x[12] = -1;
  for (int channels : {1, 2}) {
    std::vector<int16_t> interleaved;
    for (int16_t v : x) {
      for (int c = 0; c < channels; ++c) {
        interleaved.push_back(c == 0 ? v : static_cast<int16_t>(-(v / 2)));
      }
    }
    for (const auto& [name, format] : {std::pair{"wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16},
                                       std::pair{"aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_16},
                                       std::pair{"flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16}}) {
      const std::string path = (dir / ("pcm16_" + std::to_string(channels) + "." + name)).string();
      ASSERT_TRUE(WritePcm16(path, interleaved, channels, format)) << path;
      const std::vector<float> reference = LibsndfileMono(path);
      ASSERT_EQ(reference.size(), x.size()) << path;
      Result<Signal> signal = DecodeMono(path);
      ASSERT_TRUE(signal.ok()) << signal.error().ToString();
      ASSERT_EQ(signal->samples.size(), reference.size()) << path;
      EXPECT_EQ(
          std::memcmp(signal->samples.data(), reference.data(), reference.size() * sizeof(float)),
          0)
          << path;
      EXPECT_EQ(signal->samples[10], channels == 1 ? -1.0f : -0.25f) << path;
      EXPECT_EQ(signal->samples[11], channels == 1 ? 32767.0f / 32768.0f : 16384.0f / 65536.0f)
          << path;
    }
  }
}

TEST(DecodeTest, StreamingBlockSizeDoesNotChangeTheResult) {
  auto path = (TempDir() / "tone.wav").string();
  ASSERT_TRUE(WriteAudio(path, Tone(300, 16000, 0.7), 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  DecodeOptions small;
  small.block_frames = 7;
  auto a = DecodeMono(path), b = DecodeMono(path, small);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->samples, b->samples);
  small.target_rate_hz = 8000;
  DecodeOptions big;
  big.target_rate_hz = 8000;
  auto c = DecodeMono(path, small), d = DecodeMono(path, big);
  ASSERT_TRUE(c.ok() && d.ok());
  ASSERT_EQ(c->samples.size(), d->samples.size());
  for (size_t i = 0; i < c->samples.size(); ++i) EXPECT_NEAR(c->samples[i], d->samples[i], 1e-5);
}

TEST(DecodeTest, StreamGivesTheDecodedSamplesBlockByBlock) {
  auto path = (TempDir() / "stream.wav").string();
  ASSERT_TRUE(WriteAudio(path, Tone(200, 22050, 1.3), 22050, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
  for (double rate : {0.0, 16000.0}) {
    DecodeOptions options;
    options.target_rate_hz = rate;
    options.block_frames = 1000;
    auto whole = DecodeMono(path, options);
    ASSERT_TRUE(whole.ok());
    auto stream = MonoStream::Open(path, options);
    ASSERT_TRUE(stream.ok()) << stream.error().ToString();
    EXPECT_EQ(stream->sample_rate(), rate > 0 ? rate : 22050.0);
    std::vector<float> all, block;
    int blocks = 0;
    while (true) {
      block.clear();
      Result<bool> more = stream->Read(block);
      ASSERT_TRUE(more.ok());
      if (!*more) break;
      EXPECT_LE(block.size(), rate > 0 ? 1000u : 1000u + 1024u);
      all.insert(all.end(), block.begin(), block.end());
      ++blocks;
    }
    EXPECT_GT(blocks, 20);
    EXPECT_EQ(all, whole->samples);
    EXPECT_EQ(stream->source().frames, 28665);
    Result<bool> after = stream->Read(block);  // Stays at the end.
    ASSERT_TRUE(after.ok());
    EXPECT_FALSE(*after);
  }
}

// One channel of 16-bit PCM at its own rate comes as the file's integers too: the same
// samples (integer / 32768), from any sample on; other layouts do not.
TEST(DecodeTest, StreamGivesTheIntegersOfMono16BitPcm) {
  const auto dir = TempDir();
  const auto path = (dir / "integers.wav").string();
  ASSERT_TRUE(WriteAudio(path, Tone(200, 16000, 1.3), 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  DecodeOptions options;
  options.block_frames = 1000;
  auto whole = DecodeMono(path, options);
  ASSERT_TRUE(whole.ok());
  const auto n = static_cast<int64_t>(whole->samples.size());
  for (int64_t from : {int64_t{0}, int64_t{1}, int64_t{12345}, n - 7}) {
    auto stream = MonoStream::Open(path, options);
    ASSERT_TRUE(stream.ok());
    ASSERT_TRUE(stream->integers());
    if (from > 0) {
      ASSERT_TRUE(stream->SeekIntegers(from).ok());
    }
    std::vector<int16_t> integers(static_cast<size_t>(n - from + 100), 0);
    Result<int64_t> got = stream->ReadIntegersInto(integers.data(), std::ssize(integers));
    ASSERT_TRUE(got.ok()) << got.error().ToString();
    ASSERT_EQ(*got, n - from);  // Fewer than asked for: the end of the file.
    for (int64_t i = 0; i < *got; ++i) {
      ASSERT_EQ(static_cast<float>(integers[static_cast<size_t>(i)]) / 32768.0f,
                whole->samples[static_cast<size_t>(from + i)])
          << from << " " << i;
    }
  }
  auto stream = MonoStream::Open(path, options);
  EXPECT_FALSE(stream->SeekIntegers(n + 1).ok());
  // Resampled, several channels, or floats: not integers.
  DecodeOptions resampled;
  resampled.target_rate_hz = 22050.0;
  EXPECT_FALSE(MonoStream::Open(path, resampled)->integers());
  const auto stereo = (dir / "stereo16.wav").string();
  ASSERT_TRUE(WriteAudio(stereo, std::vector<float>(3200, 0.25f), 16000, 2,
                         SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  EXPECT_FALSE(MonoStream::Open(stereo)->integers());
  const auto floats = (dir / "float.wav").string();
  ASSERT_TRUE(WriteAudio(floats, Tone(200, 16000, 0.2), 16000, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
  EXPECT_FALSE(MonoStream::Open(floats)->integers());
}

TEST(DecodeTest, StreamReportsAShortFileWhenItEnds) {
  auto dir = TempDir();
  auto path = (dir / "short.wav").string();
  ASSERT_TRUE(WriteAudio(path, Tone(200, 16000, 1.0), 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  std::string bytes = ReadFile(path);
  auto cut = (dir / "cut.wav").string();
  WriteFile(cut, bytes.substr(0, bytes.size() - 4000));
  auto stream = MonoStream::Open(cut);
  if (!stream.ok()) {  // libsndfile noticed from the header already.
    EXPECT_NE(stream.error().ToString().find("cut.wav"), std::string::npos);
    return;
  }
  std::vector<float> out;
  Result<bool> more = true;
  while (more.ok() && *more) more = stream->Read(out);
  ASSERT_FALSE(more.ok());
  EXPECT_NE(more.error().ToString().find("cut.wav"), std::string::npos);
}

// A program's own samples (the C API, the Python module) mix and check as a file does.
TEST(SignalFromSamplesTest, GivesTheSignalOfTheDecodedFile) {
  auto dir = TempDir();
  std::vector<float> interleaved;
  const std::vector<float> left = Tone(210, 11025, 0.6, 0.3), right = Tone(330, 11025, 0.6, 0.7);
  for (size_t i = 0; i < left.size(); ++i) {
    interleaved.push_back(left[i]);
    interleaved.push_back(right[i]);
    interleaved.push_back(0.1f * left[i] - right[i]);
  }
  const std::string path = (dir / "three.wav").string();
  ASSERT_TRUE(WriteAudio(path, interleaved, 11025, 3, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
  Result<Signal> decoded = DecodeMono(path);
  Result<Signal> held = SignalFromSamples(interleaved, 3, 11025.0, "held");
  ASSERT_TRUE(decoded.ok() && held.ok()) << held.error().ToString();
  EXPECT_EQ(held->samples, decoded->samples);  // Bit for bit.
  EXPECT_EQ(held->sample_rate, 11025.0);
  EXPECT_EQ(held->source.channels, 3);
  EXPECT_EQ(held->source.frames, static_cast<int64_t>(left.size()));
  EXPECT_EQ(held->source.path, "held");
  Result<Signal> mono = SignalFromSamples(left, 1, 11025.0);
  ASSERT_TRUE(mono.ok());
  EXPECT_EQ(mono->samples, left);
}

TEST(SignalFromSamplesTest, RefusesWhatADecodedFileCannotHold) {
  const std::vector<float> tone = Tone(200, 16000, 0.1);
  auto fails = [](Result<Signal> r, ErrorCode code, const std::string& words) {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, code);
    EXPECT_NE(r.error().ToString().find(words), std::string::npos) << r.error().ToString();
  };
  fails(SignalFromSamples({}, 1, 16000.0), ErrorCode::kData, "no audio samples");
  fails(SignalFromSamples(tone, 0, 16000.0), ErrorCode::kInvalidArgument, "channel count 0");
  fails(SignalFromSamples(tone, 257, 16000.0), ErrorCode::kInvalidArgument, "channel count 257");
  fails(SignalFromSamples(std::span(tone).first(5), 2, 16000.0), ErrorCode::kInvalidArgument,
        "5 samples are not a whole number of 2-channel frames");
  for (double rate : {0.0, -8000.0, 2e6, std::numeric_limits<double>::quiet_NaN(),
                      std::numeric_limits<double>::infinity()}) {
    fails(SignalFromSamples(tone, 1, rate), ErrorCode::kInvalidArgument, "implausible sample rate");
  }
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity()}) {
    std::vector<float> x = tone;
    x[801] = bad;  // Frame 400 of two channels.
    fails(SignalFromSamples(x, 2, 16000.0, "buffer"), ErrorCode::kData,
          "buffer: sample 400 (at 0.025000 s) is not a finite number");
  }
}

TEST(DecodeTest, ResamplingKeepsDurationAndFrequency) {
  auto path = (TempDir() / "tone44.wav").string();
  ASSERT_TRUE(WriteAudio(path, Tone(440, 44100, 2.0), 44100, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  DecodeOptions options;
  options.target_rate_hz = 16000;
  auto s = DecodeMono(path, options);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->sample_rate, 16000);
  EXPECT_NEAR(static_cast<double>(s->samples.size()), 32000, 2);
  // Zero crossings of a 440 Hz tone over the middle second.
  int crossings = 0;
  for (size_t i = 8001; i < 24000; ++i) {
    if ((s->samples[i - 1] < 0) != (s->samples[i] < 0)) ++crossings;
  }
  EXPECT_NEAR(crossings, 880, 2);
}

TEST(DecodeTest, RealRecordings) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  // BEAT2: 16 kHz mono 32-bit float (format tag 3), 64.10 s.
  auto beat = DecodeMono(testing::SharedPath("corpus/beat2/2_scott_0_1_1.wav"));
  ASSERT_TRUE(beat.ok()) << beat.error().ToString();
  EXPECT_EQ(beat->sample_rate, 16000);
  EXPECT_NEAR(beat->duration_s(), 64.10, 0.01);
  EXPECT_NE(beat->source.encoding.find("32 bit float"), std::string::npos) << beat->source.encoding;
  // FDA-UE: 20 kHz int16.
  auto fda = DecodeMono(testing::SharedPath("pitch/fda_ue/rl001.wav"));
  ASSERT_TRUE(fda.ok()) << fda.error().ToString();
  EXPECT_EQ(fda->sample_rate, 20000);
  EXPECT_NE(fda->source.encoding.find("16 bit"), std::string::npos) << fda->source.encoding;
  float peak = 0;
  for (float v : fda->samples) peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.05f);
  EXPECT_LE(peak, 1.0f);
}

// --- Bad input: one case each, every message names the file and the reason. ---

void ExpectFails(const std::string& path, const std::string& reason) {
  auto s = DecodeMono(path);
  ASSERT_FALSE(s.ok()) << path;
  std::string text = s.error().ToString();
  EXPECT_NE(text.find(path), std::string::npos) << text;
  EXPECT_NE(text.find(reason), std::string::npos) << text;
}

std::string WavBytes(const fs::path& dir, int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  auto path = (dir / "ok.wav").string();
  EXPECT_TRUE(WriteAudio(path, Tone(200, 16000, 0.5), 16000, 1, format));
  return ReadFile(path);
}

void PutU32(std::string& bytes, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

TEST(DecodeBadInputTest, MissingFile) {
  ExpectFails((TempDir() / "nope.wav").string(), "no such file");
}

TEST(DecodeBadInputTest, Directory) { ExpectFails(TempDir().string(), "is a directory"); }

TEST(DecodeBadInputTest, NotAudio) {
  auto path = (TempDir() / "notes.wav").string();
  WriteFile(path, "this is not a recording\n");
  ExpectFails(path, "not a readable audio file");
}

TEST(DecodeBadInputTest, ZeroLengthFile) {
  auto path = (TempDir() / "empty.wav").string();
  WriteFile(path, "");
  ExpectFails(path, "not a readable audio file");
}

TEST(DecodeBadInputTest, WavWithoutSamples) {
  auto path = (TempDir() / "nodata.wav").string();
  ASSERT_TRUE(WriteAudio(path, {}, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  ExpectFails(path, "no audio samples");
}

TEST(DecodeBadInputTest, TruncatedWav) {
  auto dir = TempDir();
  std::string bytes = WavBytes(dir);
  auto path = (dir / "truncated.wav").string();
  WriteFile(path, bytes.substr(0, bytes.size() / 2));  // Header still claims 0.5 s.
  ExpectFails(path, "header sizes do not match the file");
}

TEST(DecodeBadInputTest, HeaderThatLiesAboutItsSize) {
  auto dir = TempDir();
  std::string bytes = WavBytes(dir);
  // Canonical 44-byte header from libsndfile: RIFF size at 4, data size at 40.
  ASSERT_EQ(bytes.substr(36, 4), "data");
  PutU32(bytes, 4, 0x7ffffff0u);
  PutU32(bytes, 40, 0x7fffff00u);
  auto path = (dir / "lying.wav").string();
  WriteFile(path, bytes);
  ExpectFails(path, "header sizes do not match the file");
}

TEST(DecodeBadInputTest, NanAndInfinitySamples) {
  auto dir = TempDir();
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    // Anywhere in a block of the decoder's scan, the first of several reported.
    for (size_t at : {0, 255, 256, 1234, 4799}) {
      std::vector<float> x = Tone(200, 16000, 0.3);
      x[at] = bad;
      x[4799] = bad;
      auto path = (dir / "nan.wav").string();
      ASSERT_TRUE(WriteAudio(path, x, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT));
      ExpectFails(path, "sample " + std::to_string(at) + " ");
    }
  }
}

TEST(DecodeBadInputTest, EveryPrefixOfAFileDecodesOrFailsCleanly) {
  auto dir = TempDir();
  std::string bytes = WavBytes(dir, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  for (size_t n = 0; n < bytes.size(); n += 37) {
    auto view = std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(bytes.data()), n);
    auto s = DecodeMonoFromMemory(view, "prefix.wav");
    if (s.ok()) {
      EXPECT_GT(s->samples.size(), 0u);
    } else {
      EXPECT_FALSE(s.error().message.empty());
    }
  }
}

TEST(DecodeBadInputTest, CorruptBytesNeverCrash) {
  auto dir = TempDir();
  std::string bytes = WavBytes(dir, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  for (size_t at = 0; at < 64; ++at) {
    for (uint8_t v : {0x00, 0xff, 0x7f}) {
      std::string copy = bytes;
      copy[at] = static_cast<char>(v);
      auto view =
          std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(copy.data()), copy.size());
      auto s = DecodeMonoFromMemory(view, "corrupt.wav");
      if (s.ok()) {
        for (float x : s->samples) ASSERT_TRUE(std::isfinite(x));
      }
    }
  }
}

}  // namespace
}  // namespace headmotion::audio
