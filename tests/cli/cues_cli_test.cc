// Cues through the built binary: synth --cues (JSON and CSV) moves the head at the cues, bad
// cue files give one line naming the file and the line or pointer with no output written, and
// live --cues reads JSON lines from a file and from a FIFO as they arrive, and OSC messages on a
// loopback UDP port (bad datagrams warned about, at most one line a second, and ignored).
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunCli;
using testing::WriteFile;

// Mean yaw (degrees) of a motion file over [from_s, to_s).
double MeanYaw(const std::string& path, double from_s, double to_s) {
  Result<motion::HeadTrack> t = motion::ImportHeadTrack(path, {});
  HM_ASSERT(t.ok());
  double sum = 0.0;
  int n = 0;
  for (int64_t i = 0; i < t->size(); ++i) {
    const double time = static_cast<double>(i) / t->fps;
    if (time < from_s || time >= to_s) continue;
    sum += motion::ToYawPitchRoll(t->rotations[static_cast<size_t>(i)]).yaw;
    ++n;
  }
  return n > 0 ? sum / n * testing::kDegreesPerRadian : NAN;
}

// Pitch (degrees, positive face down) of a motion file at every frame.
std::vector<double> Pitches(const std::string& path, double* fps) {
  Result<motion::HeadTrack> t = motion::ImportHeadTrack(path, {});
  HM_ASSERT(t.ok());
  *fps = t->fps;
  std::vector<double> out;
  for (const auto& q : t->rotations) {
    out.push_back(motion::ToYawPitchRoll(q).pitch * testing::kDegreesPerRadian);
  }
  return out;
}

// A nod at time_s: a pitch maximum within 0.15 s of it whose rise and fall within 0.35 s are
// each at least min_deg (the detector of scripts/measure-cues.sh).
bool HasNodAt(const std::string& path, double time_s, double min_deg) {
  double fps = 0.0;
  const std::vector<double> p = Pitches(path, &fps);
  auto frame = [&](double t) {
    return std::clamp<int64_t>(std::llround(t * fps), 0, static_cast<int64_t>(p.size()) - 1);
  };
  int64_t peak = frame(time_s - 0.15);
  for (int64_t i = peak; i <= frame(time_s + 0.15); ++i) {
    if (p[static_cast<size_t>(i)] > p[static_cast<size_t>(peak)]) peak = i;
  }
  const double top = p[static_cast<size_t>(peak)];
  const double peak_s = static_cast<double>(peak) / fps;
  double before = top, after = top;
  for (int64_t i = frame(peak_s - 0.35); i < peak; ++i)
    before = std::min(before, p[static_cast<size_t>(i)]);
  for (int64_t i = peak + 1; i <= frame(peak_s + 0.35); ++i)
    after = std::min(after, p[static_cast<size_t>(i)]);
  return top - before >= min_deg && top - after >= min_deg;
}

// A UDP port on 127.0.0.1 that was free a moment ago.
int FreeUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  HM_ASSERT(fd >= 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  HM_ASSERT(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  socklen_t size = sizeof a;
  HM_ASSERT(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) == 0);
  close(fd);
  return ntohs(a.sin_port);
}

// One OSC message of float32 arguments (OSC 1.0, encoded here independently of oscpack).
std::string OscMessage(const std::string& address, const std::vector<float>& args) {
  auto pad = [](std::string& out, const std::string& text) {
    out += text;
    out.append(4 - text.size() % 4, '\0');
  };
  std::string out;
  pad(out, address);
  pad(out, "," + std::string(args.size(), 'f'));
  for (float f : args) {
    uint32_t bits = 0;
    std::memcpy(&bits, &f, 4);
    bits = htonl(bits);
    out.append(reinterpret_cast<const char*>(&bits), 4);
  }
  return out;
}

class CuesCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(HEADMOTION_DEFAULT_DB_FILE)) GTEST_SKIP() << "default database not built";
    if (!testing::HaveShared()) GTEST_SKIP() << "../shared not found";
    dir_ = testing::TempDir();
    speech_ = testing::SharedPath("corpus/styletalk/Obama_clip2.wav");
    short_ = testing::SharedPath("corpus/styletalk/feifeili_clip1.wav");  // 10 s.
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
  std::string speech_, short_;
};

TEST_F(CuesCliTest, JsonAndCsvCuesGiveTheSameMotion) {
  WriteFile(Path("c.json"), R"([{"time_s": 1.5, "kind": "nod"},
    {"time_s": 3, "kind": "look_at", "yaw_deg": 30, "pitch_deg": 0, "duration_s": 0.5}])");
  WriteFile(Path("c.csv"),
            "time_s,kind,strength,duration_s,yaw_deg,pitch_deg\n"
            "1.5,nod,,,,\n3,look_at,,0.5,30,0\n");
  const CommandResult a =
      RunCli({"synth", speech_, "--cues", Path("c.json"), "-o", Path("a.csv"), "-q"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const CommandResult b =
      RunCli({"synth", speech_, "--cues", Path("c.csv"), "-o", Path("b.csv"), "-q"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const CommandResult plain = RunCli({"synth", speech_, "-o", Path("p.csv"), "-q"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(testing::ReadFile(Path("a.csv")), testing::ReadFile(Path("b.csv")));
  EXPECT_NE(testing::ReadFile(Path("a.csv")), testing::ReadFile(Path("p.csv")));
  EXPECT_NEAR(MeanYaw(Path("a.csv"), 4.0, 8.0) - MeanYaw(Path("p.csv"), 4.0, 8.0), 30.0, 2.0);
}

TEST_F(CuesCliTest, BadCueFilesGiveOneLineAndNoOutput) {
  struct Case {
    const char* name;
    const char* text;
    const char* expect;  // After "headmotion: <file>: ".
  };
  const Case cases[] = {
      {"missing.json", R"([{"time_s": 1, "kind": "nod"}, {"kind": "nod"}])",
       "/1: missing field 'time_s'"},
      {"kind.csv", "time_s,kind\n1,nod\n2,wave\n", "line 3: unknown kind 'wave'"},
      {"late.json", R"({"cues": [{"time_s": 1000, "kind": "tilt"}]})",
       "/cues/0: time_s 1000 s lies outside the audio"},
      {"overlap.csv", "time_s,kind\n2,shake\n2.4,nod\n",
       "line 3: nod (2.1 to 2.7 s) overlaps the shake at line 2"},
  };
  for (const Case& c : cases) {
    const std::string cues = Path(c.name), out = Path(std::string(c.name) + ".bvh");
    WriteFile(cues, c.text);
    const CommandResult r = RunCli({"synth", speech_, "--cues", cues, "-o", out});
    EXPECT_NE(r.exit_code, 0) << c.name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(cues + ": " + c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  const CommandResult none =
      RunCli({"synth", speech_, "--cues", Path("absent.json"), "-o", Path("x.bvh")});
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.err.find(Path("absent.json")), std::string::npos) << none.err;
}

TEST_F(CuesCliTest, LiveReadsCueLinesFromAFileAndAFifo) {
  const std::string lines = Path("cues.jsonl");
  WriteFile(lines,
            "{\"time_s\": 3, \"kind\": \"look_at\", \"yaw_deg\": -25, \"pitch_deg\": 0}\n\n"
            "{\"time_s\": 6, \"kind\": \"still\", \"duration_s\": 1}\n");
  const CommandResult cued = RunCli(
      {"live", short_, "--cues", lines, "-o", Path("live.csv"), "--send", "jsonl:/dev/null", "-q"});
  ASSERT_EQ(cued.exit_code, 0) << cued.err;
  const CommandResult plain =
      RunCli({"live", short_, "-o", Path("plain.csv"), "--send", "jsonl:/dev/null", "-q"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NEAR(MeanYaw(Path("live.csv"), 4.0, 5.8) - MeanYaw(Path("plain.csv"), 4.0, 5.8), -25.0,
              2.0);
  // A FIFO written while the stream runs (a cue every half second of the writer's clock; the
  // file plays at its own speed).
  const std::string fifo = Path("cues.fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    const std::string cue =
        "{\"time_s\": 0, \"kind\": \"look_at\", \"yaw_deg\": 20, \"pitch_deg\": 0}\n";
    (void)!write(fd, cue.data(), cue.size());
    close(fd);
  });
  const CommandResult piped = RunCli({"live", short_, "--realtime", "--cues", fifo, "-o",
                                      Path("fifo.csv"), "--send", "jsonl:/dev/null", "-q"});
  writer.join();
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_NEAR(MeanYaw(Path("fifo.csv"), 4.0, 8.0) - MeanYaw(Path("plain.csv"), 4.0, 8.0), 20.0,
              3.0);
  // A bad line stops the stream with one line naming it.
  WriteFile(Path("bad.jsonl"),
            "{\"time_s\": 1, \"kind\": \"nod\"}\n{\"time_s\": 2, \"kind\": \"blink\"}\n");
  const CommandResult bad =
      RunCli({"live", short_, "--cues", Path("bad.jsonl"), "--send", "jsonl:/dev/null"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find(Path("bad.jsonl") + ": line 2: unknown kind 'blink'"), std::string::npos)
      << bad.err;
}

TEST_F(CuesCliTest, LiveTakesCuesAsOscMessagesOnALoopbackPort) {
  const CommandResult plain =
      RunCli({"live", short_, "-o", Path("plain.csv"), "--send", "jsonl:/dev/null", "-q"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  // While the file plays at its own speed, every 0.1 s (at most 60 times, 127.0.0.1 only): a
  // nod of strength 2 at 5 s, a turn to the right for now, and a datagram that is no OSC.
  // The first nod that arrives is taken, its repeats overlap it; a turn is taken whenever the
  // last one has ended. The repeats that overlap and the datagrams that are no OSC are warned
  // about and ignored.
  const int port = FreeUdpPort();
  const std::string url = "osc://127.0.0.1:" + std::to_string(port);
  std::atomic<bool> done{false};
  int bad_sent = 0;
  std::thread sender([&] {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return;
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<uint16_t>(port));
    const std::string nod = OscMessage("/headmotion/cue/nod/at", {5.0f, 2.0f});
    const std::string turn = OscMessage("/headmotion/cue/look_at", {-25.0f, 0.0f});
    const std::string junk = "not osc";
    for (int i = 0; i < 60 && !done; ++i) {
      for (const std::string* d : {&nod, &turn, &junk}) {
        (void)sendto(fd, d->data(), d->size(), 0, reinterpret_cast<const sockaddr*>(&to),
                     sizeof to);
      }
      ++bad_sent;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    close(fd);
  });
  const CommandResult cued = RunCli({"live", short_, "--realtime", "--cues", url, "-o",
                                     Path("osc.csv"), "--send", "jsonl:/dev/null"});
  done = true;
  sender.join();
  ASSERT_EQ(cued.exit_code, 0) << cued.err;
  EXPECT_NE(cued.err.find("headmotion: live: cues on " + url + "\n"), std::string::npos)
      << cued.err;
  // The nod once; the turn once and again whenever the last one has ended.
  const size_t counts = cued.err.find(url + ": cues ");
  ASSERT_NE(counts, std::string::npos) << cued.err;
  long taken = 0, ignored = 0;
  ASSERT_EQ(std::sscanf(cued.err.c_str() + counts + url.size(), ": cues %ld, ignored %ld", &taken,
                        &ignored),
            2)
      << cued.err;
  EXPECT_GE(taken, 2);
  EXPECT_GE(ignored, bad_sent);
  EXPECT_TRUE(HasNodAt(Path("osc.csv"), 5.0, 2.0));
  EXPECT_NEAR(MeanYaw(Path("osc.csv"), 4.0, 8.0) - MeanYaw(Path("plain.csv"), 4.0, 8.0), -25.0,
              3.0);
  // The bad datagrams: warned about (not OSC), rate-limited to fewer lines than were sent.
  int64_t warnings = 0;
  for (size_t at = 0; (at = cued.err.find("headmotion: warning: " + url, at)) != std::string::npos;
       ++at) {
    ++warnings;
  }
  EXPECT_GE(warnings, 1) << cued.err;
  EXPECT_LT(warnings, bad_sent) << cued.err;
  EXPECT_NE(cued.err.find(url + ": not an OSC packet"), std::string::npos) << cued.err;
  // A port that is already taken, and a malformed URL: one error line before any audio.
  const CommandResult bad_url = RunCli({"live", short_, "--cues", "osc://127.0.0.1"});
  EXPECT_NE(bad_url.exit_code, 0);
  EXPECT_NE(bad_url.err.find("--cues osc://127.0.0.1: name the port"), std::string::npos)
      << bad_url.err;
  const int holder = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(holder, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(holder, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t size = sizeof a;
  ASSERT_EQ(getsockname(holder, reinterpret_cast<sockaddr*>(&a), &size), 0);
  const std::string busy = "osc://:" + std::to_string(ntohs(a.sin_port));
  const CommandResult in_use = RunCli({"live", short_, "--cues", busy});
  close(holder);
  EXPECT_NE(in_use.exit_code, 0);
  EXPECT_EQ(std::count(in_use.err.begin(), in_use.err.end(), '\n'), 1) << in_use.err;
  EXPECT_NE(in_use.err.find("--cues " + busy + ": cannot listen on 127.0.0.1:"), std::string::npos)
      << in_use.err;
}

}  // namespace
}  // namespace headmotion
