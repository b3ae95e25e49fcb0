// Cues through the built binary: synth --cues (JSON and CSV) moves the head at the cues, bad
// cue files give one line naming the file and the line or pointer with no output written, and
// live --cues reads JSON lines from a file and from a FIFO as they arrive.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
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

}  // namespace
}  // namespace headmotion
