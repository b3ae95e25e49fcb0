// The `headmotion pitch` contract, through the built binary.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <filesystem>
#include <sstream>

#include "headmotion/core/text.h"
#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCli;
using testing::TempDir;

const char* const kLibrivox = testing::kLibriVoxClip;

std::string VoiceFile(const fs::path& dir) {
  auto path = (dir / "voice.wav").string();
  auto x =
      testing::SynthVoice(16000, 1.0, [](double t) { return t > 0.2 && t < 0.8 ? 150.0 : 0.0; });
  EXPECT_TRUE(testing::WriteAudio(path, x, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  return path;
}

// The libraries the dynamic loader opened for a run of the CLI (glibc's LD_DEBUG=files trace on
// standard error), e.g. "libsndfile.so.1".
std::string LoaderTrace(const std::vector<std::string>& args) {
  setenv("LD_DEBUG", "files", 1);
  const testing::CommandResult r = RunCli(args);
  unsetenv("LD_DEBUG");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.err;
}

// matio, cairo, PortAudio, libzip and libsoxr (with the HDF5, X11, JACK, OpenSSL and OpenMP
// libraries behind them) are opened by the commands that use them, not by every command at
// start-up.
TEST(PitchCliTest, LoadsNeitherTheFigureNorTheMatlabNorTheMicrophoneLibraries) {
  auto dir = TempDir();
  const std::string pitch = LoaderTrace({"pitch", VoiceFile(dir), "-o", (dir / "f0.csv").string()});
  EXPECT_NE(pitch.find("file=libsndfile.so"), std::string::npos) << "no loader trace";
  for (const char* lazy : {"file=libcairo.so", "file=libmatio.so", "file=libportaudio.so",
                           "file=libhdf5", "file=libX11.so", "file=libzip.so", "file=libcrypto.so",
                           "file=libsoxr.so", "file=libgomp.so"}) {
    EXPECT_EQ(pitch.find(lazy), std::string::npos) << lazy;
  }
  // A figure opens cairo when it draws (resampling opens libsoxr: DecodeTest.Resampling*).
  const std::string figure =
      LoaderTrace({"plot-pitch", VoiceFile(dir), "-o", (dir / "f0.png").string()});
  EXPECT_NE(figure.find("file=libcairo.so"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "f0.png"));
}

TEST(PitchCliTest, CsvToStdoutByDefault) {
  auto dir = TempDir();
  auto r = RunCli({"pitch", VoiceFile(dir)});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("time_s,f0_hz,strength,intensity_db", 0), 0u);
  int rows = 0, voiced = 0;
  double previous = -1;
  while (std::getline(in, line)) {
    auto cells = Split(line, ',');
    ASSERT_GE(cells.size(), 4u);
    double t = *ParseDouble(cells[0]), f0 = *ParseDouble(cells[1]);
    EXPECT_NEAR(previous < 0 ? 1.0 / 120 : t - previous, 1.0 / 120, previous < 0 ? 1.0 : 1e-6);
    previous = t;
    ++rows;
    if (f0 > 0) {
      ++voiced;
      EXPECT_GT(t, 0.17);
      EXPECT_LT(t, 0.83);
      // Frames whose 40 ms window straddles an edge may lock onto the formant ringing.
      if (t > 0.22 && t < 0.78) {
        EXPECT_NEAR(f0, 150.0, 1.5) << t;
      }
    }
  }
  // (1.0 - 0.04) * 120 + 1 frames, about 0.6 s voiced.
  EXPECT_EQ(rows, 116);
  EXPECT_NEAR(voiced, 72, 6);
}

TEST(PitchCliTest, OptionsAndFormats) {
  auto dir = TempDir();
  std::string wav = VoiceFile(dir);
  auto json = (dir / "p.json").string(), tier = (dir / "p.PitchTier").string();
  auto r = RunCli({"pitch", wav, "-o", json, "--format", "json", "--floor", "60", "--ceiling",
                   "500", "--time-step", "0.01"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadFile(json).find("\"floor_hz\":60.0"), std::string::npos);
  EXPECT_NE(ReadFile(json).find("\"time_step_s\":0.01"), std::string::npos);
  // The speaker's range (150 Hz voice: 0.75 * 150 .. 1.5 * 150), or with --single-pass the
  // range given.
  EXPECT_NE(ReadFile(json).find("\"speaker_range\":true"), std::string::npos);
  EXPECT_NE(ReadFile(json).find("\"search_floor_hz\":112."), std::string::npos) << ReadFile(json);
  EXPECT_NE(ReadFile(json).find("\"search_ceiling_hz\":22"), std::string::npos);
  r = RunCli({"pitch", wav, "-o", json, "--format", "json", "--floor", "60", "--single-pass"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadFile(json).find("\"speaker_range\":false"), std::string::npos);
  EXPECT_NE(ReadFile(json).find("\"search_floor_hz\":60.0"), std::string::npos);
  EXPECT_NE(ReadFile(json).find("\"search_ceiling_hz\":600.0"), std::string::npos);
  r = RunCli({"pitch", wav, "-o", tier, "--format", "pitchtier"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadFile(tier).find("Object class = \"PitchTier\""), std::string::npos);
  r = RunCli({"pitch", wav, "--format", "xml"});
  EXPECT_NE(r.exit_code, 0);
}

TEST(PitchCliTest, RealLibrivoxRecording) {
  if (!fs::exists(kLibrivox)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  auto out = (TempDir() / "pitch.csv").string();
  auto r = RunCli({"pitch", kLibrivox, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(ReadFile(out));
  std::string line;
  std::getline(in, line);
  int rows = 0, voiced = 0;
  double sum = 0;
  while (std::getline(in, line)) {
    double f0 = *ParseDouble(Split(line, ',')[1]);
    ++rows;
    if (f0 > 0) {
      ++voiced;
      sum += f0;
    }
  }
  EXPECT_EQ(rows, 848);  // 7.1 s at 120 frames per second, as Praat places them.
  EXPECT_GT(voiced, rows / 3);
  double mean = sum / voiced;  // A male reader.
  EXPECT_GT(mean, 85);
  EXPECT_LT(mean, 140);
}

// The frames are analysed on several threads; the file must not depend on how many. The
// corpus recording is over a minute long, so the speaker's range comes from pieces spread
// over it, which the threads share too.
TEST(PitchCliTest, SameBytesOnAnyNumberOfThreads) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  const std::string audio = testing::SharedPath("corpus/zeggs/067_Speech_2_x_1_0.wav");
  for (const char* pass : {"", "--single-pass"}) {
    std::string reference;
    for (const char* jobs : {"1", "2", "3", "0"}) {
      auto out = (TempDir() / (std::string("pitch-") + jobs + ".csv")).string();
      std::vector<std::string> args = {"pitch", audio, "-o", out, "--jobs", jobs};
      if (*pass) args.push_back(pass);
      auto r = RunCli(args);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      if (reference.empty()) {
        reference = ReadFile(out);
        EXPECT_GT(std::count(reference.begin(), reference.end(), '\n'), 8000);
      } else {
        EXPECT_EQ(ReadFile(out), reference) << "--jobs " << jobs << " " << pass;
      }
    }
  }
}

struct BadCase {
  std::string name;
  std::function<std::string(const fs::path&)> make;  // Returns the input path.
  std::string reason;
};

TEST(PitchCliTest, BadInputGivesOneLineNonZeroExitAndNoOutput) {
  std::vector<BadCase> cases = {
      {"missing", [](const fs::path& d) { return (d / "missing.wav").string(); }, "no such file"},
      {"directory", [](const fs::path& d) { return d.string(); }, "is a directory"},
      {"not audio",
       [](const fs::path& d) {
         testing::WriteFile(d / "text.wav", "hello");
         return (d / "text.wav").string();
       },
       "not a readable audio file"},
      {"zero length",
       [](const fs::path& d) {
         testing::WriteFile(d / "zero.wav", "");
         return (d / "zero.wav").string();
       },
       "not a readable audio file"},
      {"too short",
       [](const fs::path& d) {
         auto p = (d / "short.wav").string();
         testing::WriteAudio(p, std::vector<float>(160, 0.1f), 16000, 1,
                             SF_FORMAT_WAV | SF_FORMAT_PCM_16);
         return p;
       },
       "shorter than one pitch analysis window"},
      {"low rate",
       [](const fs::path& d) {
         auto p = (d / "low.wav").string();
         testing::WriteAudio(p, std::vector<float>(1000, 0.1f), 1000, 1,
                             SF_FORMAT_WAV | SF_FORMAT_PCM_16);
         return p;
       },
       "too low for a pitch ceiling"},
      {"nan",
       [](const fs::path& d) {
         auto p = (d / "nan.wav").string();
         std::vector<float> x(16000, 0.1f);
         x[500] = std::numeric_limits<float>::quiet_NaN();
         testing::WriteAudio(p, x, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
         return p;
       },
       "not a finite number"},
  };
  for (const BadCase& c : cases) {
    auto dir = TempDir() / c.name;
    fs::create_directories(dir);
    std::string input = c.make(dir);
    auto out = dir / "out.csv";
    auto r = RunCli({"pitch", input, "-o", out.string()});
    EXPECT_NE(r.exit_code, 0) << c.name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(input), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

TEST(PitchCliTest, SilenceIsAllUnvoicedWithAWarning) {
  auto dir = TempDir();
  auto p = (dir / "silence.wav").string();
  ASSERT_TRUE(testing::WriteAudio(p, std::vector<float>(16000, 0.0f), 16000, 1,
                                  SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  auto out = (dir / "out.csv").string();
  auto r = RunCli({"pitch", p, "-o", out});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("warning"), std::string::npos);
  std::istringstream in(ReadFile(out));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) EXPECT_EQ(*ParseDouble(Split(line, ',')[1]), 0.0);
}

TEST(PitchCliTest, UnwritableOutputLeavesNothing) {
  auto dir = TempDir();
  auto r = RunCli({"pitch", VoiceFile(dir), "-o", (dir / "missing" / "out.csv").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace headmotion
