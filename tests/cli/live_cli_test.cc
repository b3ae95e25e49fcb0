// `headmotion live` through the built binary, on real speech (a StyleTalk clip of the shared
// corpus, cut to two seconds and written as raw PCM and as a WAV file by the test): poses on
// stdout from standard input, the same poses however the input is cut, a paced file, the
// track of -o, bad samples and bytes, no sound device, SIGTERM, and a UDP receiver.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "headmotion/audio/decode.h"
#include "headmotion/motion/import.h"
#include "live/receivers.h"
#include "support/test_support.h"

extern char** environ;

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunCli;
using testing::RunCliWithInput;

constexpr int kRate = 16000;
constexpr double kSeconds = 2.0;
constexpr int kFrames = 60;  // round(2 s * 30 fps)

void ExpectOneErrorLine(const CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.rfind("headmotion: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in " << r.err;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void PutLe(std::string& out, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// The test's inputs, made once: two seconds of a real recording as s16le bytes, the same
// samples as a 16-bit WAV file (read back as exactly the floats the raw input gives), and a
// temporary folder.
class LiveCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!testing::HaveShared() || !fs::exists(HEADMOTION_DEFAULT_DB_FILE)) return;
    Result<audio::Signal> signal =
        audio::DecodeMono(testing::SharedPath("corpus/styletalk/feifeili_clip2_short.wav"),
                          audio::DecodeOptions{.target_rate_hz = kRate});
    ASSERT_TRUE(signal) << signal.error().ToString();
    // From 1 s on: speech from the start.
    const size_t first = kRate, count = static_cast<size_t>(kSeconds * kRate);
    ASSERT_GE(signal->samples.size(), first + count);
    pcm_ = new std::string;
    for (size_t i = 0; i < count; ++i) {
      const double x = std::clamp(static_cast<double>(signal->samples[first + i]), -1.0, 1.0);
      const auto v = static_cast<int16_t>(std::lround(x * 32767.0));
      PutLe(*pcm_, static_cast<uint16_t>(v), 2);
    }
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("headmotion-live-test-" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    testing::WriteFile(Path("speech.s16le"), *pcm_);
    std::string wav = "RIFF";
    PutLe(wav, static_cast<uint32_t>(36 + pcm_->size()), 4);
    wav += "WAVEfmt ";
    PutLe(wav, 16, 4);
    PutLe(wav, 1, 2);  // PCM
    PutLe(wav, 1, 2);  // mono
    PutLe(wav, kRate, 4);
    PutLe(wav, kRate * 2, 4);
    PutLe(wav, 2, 2);
    PutLe(wav, 16, 2);
    wav += "data";
    PutLe(wav, static_cast<uint32_t>(pcm_->size()), 4);
    testing::WriteFile(Path("speech.wav"), wav + *pcm_);
  }
  static void TearDownTestSuite() {
    if (dir_) fs::remove_all(*dir_);
    delete dir_;
    delete pcm_;
    dir_ = nullptr;
    pcm_ = nullptr;
  }
  void SetUp() override {
    if (!pcm_) GTEST_SKIP() << "shared corpus or default database not available";
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  // `live` with the built default database and the given arguments.
  static std::vector<std::string> Live(std::vector<std::string> args) {
    args.insert(args.begin(), {"live", "--db", HEADMOTION_DEFAULT_DB_FILE});
    return args;
  }

  static std::string* pcm_;
  static fs::path* dir_;
};
std::string* LiveCliTest::pcm_ = nullptr;
fs::path* LiveCliTest::dir_ = nullptr;

// One JSON object per frame, at k / 30 s, each a unit quaternion.
void ExpectPoseLines(const std::string& out, int frames) {
  const std::vector<std::string> lines = Lines(out);
  ASSERT_EQ(static_cast<int>(lines.size()), frames);
  for (int k = 0; k < frames; ++k) {
    const nlohmann::json j = nlohmann::json::parse(lines[k]);
    EXPECT_NEAR(j.at("time_s").get<double>(), k / 30.0, 1e-9) << lines[k];
    const auto q = j.at("quaternion_wxyz").get<std::vector<double>>();
    ASSERT_EQ(q.size(), 4u);
    EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-9);
    ASSERT_EQ(j.at("translation_m").size(), 3u);
  }
}

TEST_F(LiveCliTest, RawPcmOnStandardInputGivesOnePoseLinePerFrame) {
  CommandResult r = RunCliWithInput(Live({"-"}), Path("speech.s16le"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectPoseLines(r.out, kFrames);
  // The startup line, the summary and the count of the one sender.
  EXPECT_NE(r.err.find("- at 16000 Hz, lookahead "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("latency "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("jsonl:-: sent 60, dropped 0"), std::string::npos) << r.err;
  // The pose varies: this is motion, not a still head.
  const std::vector<std::string> lines = Lines(r.out);
  EXPECT_NE(nlohmann::json::parse(lines.front()).at("quaternion_wxyz"),
            nlohmann::json::parse(lines.back()).at("quaternion_wxyz"));
}

// A pipe whose writer cuts the bytes at odd places (inside samples too) and pauses now and
// then, so that reads see partial blocks; a regular file read in 10 ms blocks; and the WAV
// file, decoded in large blocks: the same poses to the last digit.
TEST_F(LiveCliTest, PosesDoNotDependOnHowTheInputIsCut) {
  const CommandResult file = RunCliWithInput(Live({"-", "-q"}), Path("speech.s16le"));
  ASSERT_EQ(file.exit_code, 0) << file.err;
  const CommandResult wav = RunCli(Live({Path("speech.wav"), "-q"}));
  ASSERT_EQ(wav.exit_code, 0) << wav.err;
  EXPECT_EQ(wav.out, file.out);

  const std::string fifo = Path("cut.fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    const size_t sizes[] = {1, 7, 333, 2, 4097, 641, 3, 1200};
    size_t at = 0;
    for (int i = 0; at < pcm_->size(); ++i) {
      const size_t n = std::min(sizes[i % 8], pcm_->size() - at);
      if (write(fd, pcm_->data() + at, n) != static_cast<ssize_t>(n)) break;
      at += n;
      if (i % 16 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    close(fd);
  });
  const CommandResult piped = RunCliWithInput(Live({"-", "-q"}), fifo);
  writer.join();
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.out, file.out);
  EXPECT_EQ(piped.err, "");  // -q: nothing but errors.
}

// A lower bound only: the machine may be slower than real time, never faster.
TEST_F(LiveCliTest, RealtimeFileTakesAtLeastItsDuration) {
  const auto start = std::chrono::steady_clock::now();
  const CommandResult r = RunCli(Live({Path("speech.wav"), "--realtime", "-q"}));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(seconds, 0.9 * kSeconds);
  ExpectPoseLines(r.out, kFrames);
}

TEST_F(LiveCliTest, OutputFileHoldsTheWholeTrack) {
  const std::string out = Path("whole.csv");
  const CommandResult r =
      RunCliWithInput(Live({"-", "-o", out, "--fps", "60", "-q"}), Path("speech.s16le"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(static_cast<int>(Lines(r.out).size()), 2 * kFrames);
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(out, motion::ImportOptions{});
  ASSERT_TRUE(track) << track.error().ToString();
  EXPECT_EQ(track->size(), 2 * kFrames);
  EXPECT_DOUBLE_EQ(track->fps, 60.0);
  EXPECT_TRUE(testing::HiddenFiles(*dir_).empty());
  // As in other commands, an output that is the input is refused before any work (here a
  // .csv name for the WAV file).
  const std::string link = Path("speech-link.csv");
  fs::remove(link);
  fs::create_symlink(Path("speech.wav"), link);
  ExpectOneErrorLine(RunCli(Live({link, "-o", Path("speech.wav")})), "speech.wav");
  ExpectOneErrorLine(RunCli(Live({Path("speech.wav"), "-o", link})),
                     "the same file as the audio input");
}

TEST_F(LiveCliTest, NonFiniteSampleIsOneErrorLineNamingItsTime) {
  // 32-bit float samples with a NaN at 1.5 s.
  std::string f32;
  const size_t count = static_cast<size_t>(kSeconds * kRate);
  for (size_t i = 0; i < count; ++i) {
    const auto s = static_cast<int16_t>(static_cast<uint8_t>((*pcm_)[2 * i]) |
                                        (static_cast<uint8_t>((*pcm_)[2 * i + 1]) << 8));
    float x = i == 24000 ? std::numeric_limits<float>::quiet_NaN() : s / 32768.0f;
    uint32_t bits;
    std::memcpy(&bits, &x, 4);
    PutLe(f32, bits, 4);
  }
  testing::WriteFile(Path("nan.f32le"), f32);
  const std::string out = Path("nan.bvh");
  const CommandResult r =
      RunCliWithInput(Live({"-", "--sample-format", "f32le", "-o", out, "-q"}), Path("nan.f32le"));
  ExpectOneErrorLine(r, "1.5");
  EXPECT_EQ(r.err.rfind("headmotion: error: -: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(LiveCliTest, ByteCountEndingInsideASampleDropsItWithAWarning) {
  testing::WriteFile(Path("odd.s16le"), *pcm_ + std::string(1, '\x7f'));
  const CommandResult r = RunCliWithInput(Live({"-"}), Path("odd.s16le"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectPoseLines(r.out, kFrames);
  const size_t at = r.err.find("headmotion: warning: -: ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 byte", at), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("headmotion: warning: ", at + 1), std::string::npos) << r.err;  // One.
}

// This machine and CI have no sound card: one line each, "no audio input device ...". Where
// a device exists the listing succeeds and the case has nothing to check.
TEST_F(LiveCliTest, WithoutSoundDeviceMicAndListDevicesFailInOneLine) {
  const CommandResult list = RunCli({"live", "--list-devices"});
  if (list.exit_code == 0) GTEST_SKIP() << "an audio input device exists:\n" << list.out;
  ExpectOneErrorLine(list, "no audio input device");
  EXPECT_EQ(list.out, "");
  ExpectOneErrorLine(RunCli(Live({"--mic", "-q"})), "no audio input device");
  ExpectOneErrorLine(RunCli(Live({"--mic", "USB"})), "no audio input device");
}

TEST_F(LiveCliTest, ArgumentsNamingNoOrTwoInputsAreRefused) {
  ExpectOneErrorLine(RunCli(Live({})), "no audio");
  ExpectOneErrorLine(RunCli(Live({"-", "--mic"})), "not both");
  ExpectOneErrorLine(RunCli(Live({"-", "--realtime"})), "--realtime");
  ExpectOneErrorLine(RunCli(Live({Path("speech.wav"), "--sample-format", "f32le"})),
                     "--sample-format");
  ExpectOneErrorLine(RunCli(Live({Path("speech.wav"), "-o", Path("x.mp4")})), "x.mp4");
}

// SIGTERM while a paced file plays: the stream is finished, -o written with every pose sent,
// exit 0.
TEST_F(LiveCliTest, SigtermFinishesTheStreamAndWritesTheTrack) {
  const std::string out = Path("stopped.json"), poses = Path("stopped.jsonl");
  const std::string err = Path("stopped.err");
  std::vector<std::string> args = Live({Path("speech.wav"), "--realtime", "-o", out});
  args.insert(args.begin(), testing::CliPath());
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, poses.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Poses are coming (bounded wait), then a little more audio before the signal.
  for (int i = 0; i < 500 && testing::ReadFile(poses).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(testing::ReadFile(poses).empty()) << testing::ReadFile(err);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << testing::ReadFile(err);
  EXPECT_NE(testing::ReadFile(err).find("stopped by a signal"), std::string::npos);
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(out, motion::ImportOptions{});
  ASSERT_TRUE(track) << track.error().ToString();
  const int sent = static_cast<int>(Lines(testing::ReadFile(poses)).size());
  EXPECT_EQ(track->size(), sent);
  EXPECT_GT(sent, 0);
  EXPECT_LT(sent, kFrames);  // Stopped before the end of the file.
}

TEST_F(LiveCliTest, AReaderThatGoesAwayEndsTheStreamAndTheTrackIsWritten) {
  // Standard output is a pipe whose reader has closed it: the first pose's write ends the
  // stream as a signal would, and -o still gets what was synthesised.
  const std::string out = Path("orphan.json"), err = Path("orphan.err");
  std::vector<std::string> args = Live({Path("speech.wav"), "-o", out});
  args.insert(args.begin(), testing::CliPath());
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  close(fds[0]);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << testing::ReadFile(err);
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(out, motion::ImportOptions{});
  ASSERT_TRUE(track) << track.error().ToString() << testing::ReadFile(err);
  EXPECT_GT(track->size(), 0);
}

TEST_F(LiveCliTest, SendsEveryPoseToAUdpReceiver) {
  testing::UdpReceiver receiver;
  const std::string url = "vmc://127.0.0.1:" + std::to_string(receiver.port());
  const CommandResult r = RunCliWithInput(Live({"-", "--send", url}), Path("speech.s16le"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");  // --send without jsonl:- leaves stdout alone.
  EXPECT_NE(r.err.find(url + ": sent 60, dropped 0"), std::string::npos) << r.err;
  const auto datagrams = receiver.ReceiveAll(2000, 300, 1000);
  ASSERT_EQ(static_cast<int>(datagrams.size()), kFrames);
  for (const auto& d : datagrams) {
    const auto packet = testing::ParseOsc(d);
    ASSERT_TRUE(packet);
    EXPECT_NE(packet->Find("/VMC/Ext/Bone/Pos"), nullptr);
  }
  // With jsonl:- as well, the lines come back to stdout.
  testing::UdpReceiver second;
  const CommandResult both =
      RunCliWithInput(Live({"-", "-q", "--send", "vmc://127.0.0.1:" + std::to_string(second.port()),
                            "--send", "jsonl:-"}),
                      Path("speech.s16le"));
  ASSERT_EQ(both.exit_code, 0) << both.err;
  ExpectPoseLines(both.out, kFrames);
  EXPECT_EQ(second.ReceiveAll(2000, 300, 1000).size(), static_cast<size_t>(kFrames));
}

}  // namespace
}  // namespace headmotion
