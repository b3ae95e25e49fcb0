// The promises of docs/files.md through the built binary: no output overwrites an input or
// another output, read-only files, devices and symlinks are respected, signals leave no
// temporary file, pipes work as audio, inputs are bounded, and every error is one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::HiddenFiles;
using testing::ReadFile;
using testing::RunCli;
using testing::TempDir;
using testing::WriteFile;

const char* const kLibriVox = testing::kLibriVoxClip;

// Exactly one line on stderr, starting "headmotion: error: ".
void ExpectOneErrorLine(const CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.rfind("headmotion: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in " << r.err;
}

class FileSafetyCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kLibriVox)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
    dir_ = TempDir();
    wav_ = (dir_ / "in.wav").string();
    fs::copy_file(kLibriVox, wav_);
    original_ = ReadFile(wav_);
  }
  bool HaveDatabase() const { return fs::exists(HEADMOTION_DEFAULT_DB_FILE); }
  fs::path dir_;
  std::string wav_;
  std::string original_;
};

TEST_F(FileSafetyCliTest, AnOutputThatIsAnInputIsRefusedBeforeAnyWork) {
  const std::string out = (dir_ / "e.bvh").string();
  fs::create_symlink("in.wav", dir_ / "link.wav");
  ExpectOneErrorLine(RunCli({"pitch", wav_, "-o", wav_}), "the same file as the audio input");
  ExpectOneErrorLine(RunCli({"pitch", wav_, "-o", (dir_ / "." / "in.wav").string()}),
                     "the same file as the audio input");
  if (HaveDatabase()) {
    ExpectOneErrorLine(RunCli({"synth", wav_, "-o", out, "--explain", wav_}),
                       "the --explain output is the same file as the audio input");
    ExpectOneErrorLine(RunCli({"synth", wav_, "-o", out, "--explain", (dir_ / "link.wav").string()}),
                       "the same file as the audio input");
    // The database is an input too.
    const std::string db = (dir_ / "my.hmdb").string();
    fs::copy_file(HEADMOTION_DEFAULT_DB_FILE, db);
    const std::string db_bytes = ReadFile(db);
    ExpectOneErrorLine(RunCli({"synth", wav_, "--db", db, "-o", out, "--explain", db}),
                       "the same file as the database");
    EXPECT_EQ(ReadFile(db), db_bytes);
    // Two outputs naming one file.
    const std::string json = (dir_ / "m.json").string();
    ExpectOneErrorLine(RunCli({"synth", wav_, "-o", json, "--explain", json}),
                       "give each output its own file");
    EXPECT_FALSE(fs::exists(json));
  }
  EXPECT_EQ(ReadFile(wav_), original_);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FileSafetyCliTest, DbBuildAndImportRefuseToOverwriteTheirInputs) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus missing";
  // A manifest beside its takes (symlinks to the shared files), built over itself.
  const std::string manifest = (dir_ / "manifest.json").string();
  WriteFile(manifest, R"({"format": "headmotion-corpus", "version": 1, "takes": [
    {"id": "t", "speaker": "s", "audio": "t.wav", "motion": "t.mat", "motion_format": "3dmm-mat",
     "capture": "video"}]})");
  fs::create_symlink(testing::SharedPath("corpus/styletalk/Obama_clip1.wav"), dir_ / "t.wav");
  fs::create_symlink(testing::SharedPath("corpus/styletalk/Obama_clip1.mat"), dir_ / "t.mat");
  const std::string text = ReadFile(manifest);
  ExpectOneErrorLine(RunCli({"db", "build", manifest, "-o", manifest}),
                     "the same file as the manifest");
  ExpectOneErrorLine(RunCli({"db", "build", manifest, "-o", (dir_ / "t.wav").string()}),
                     "the same file as the audio of take t");
  EXPECT_EQ(ReadFile(manifest), text);
  // An output spelt as a .csv symlink to the take's own motion file.
  fs::create_symlink("t.mat", dir_ / "alias.csv");
  ExpectOneErrorLine(
      RunCli({"import", manifest, "--take", "t", "-o", (dir_ / "alias.csv").string()}),
      "the same file as the take's motion");
  // A manifest without --take: asked for the take, not told about a format field.
  ExpectOneErrorLine(RunCli({"import", manifest, "-o", (dir_ / "x.csv").string()}),
                     "is a corpus manifest: name the take to import with --take ID (takes: t)");
}

TEST_F(FileSafetyCliTest, AManifestPathOutsideItsFolderIsFollowedButItsFileNeverQuoted) {
  // docs/formats/manifest.md: paths are followed as written; a file of the wrong format is
  // named with the format expected, its content never shown.
  const std::string manifest = (dir_ / "manifest.json").string();
  std::string up;
  for (const char* c = dir_.c_str(); *c; ++c) up += *c == '/' ? "../" : "";
  WriteFile(manifest, R"({"format": "headmotion-corpus", "version": 1, "takes": [
    {"id": "t", "speaker": "s", "audio": "in.wav", "motion": ")" + up + R"(etc/passwd",
     "motion_format": "bvh", "capture": "optical"}]})");
  CommandResult r = RunCli({"import", manifest, "--take", "t", "-o", (dir_ / "x.csv").string()});
  ExpectOneErrorLine(r, "etc/passwd: line 1, column 1: not a BVH file");
  EXPECT_EQ(r.err.find("root:"), std::string::npos) << r.err;
  // A take whose motion is a device without end is refused, not read until memory runs out.
  WriteFile(manifest, R"({"format": "headmotion-corpus", "version": 1, "takes": [
    {"id": "t", "speaker": "s", "audio": "in.wav", "motion": "/dev/zero",
     "motion_format": "bvh", "capture": "optical"}]})");
  ExpectOneErrorLine(RunCli({"db", "build", manifest, "-o", (dir_ / "z.hmdb").string()}),
                     "/dev/zero");
  ExpectOneErrorLine(RunCli({"import", manifest, "--take", "t", "-o", (dir_ / "z.csv").string()}),
                     "/dev/zero");
}

TEST_F(FileSafetyCliTest, AReadOnlyTargetIsNeverReplaced) {
  const std::string ro = (dir_ / "r.csv").string();
  WriteFile(ro, "keep");
  ASSERT_EQ(chmod(ro.c_str(), 0444), 0);
  ExpectOneErrorLine(RunCli({"pitch", wav_, "-o", ro}), "read-only (mode 0444); not replaced");
  EXPECT_EQ(ReadFile(ro), "keep");
  struct stat st {};
  ASSERT_EQ(stat(ro.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0444u);
  EXPECT_TRUE(HiddenFiles(dir_).empty());
}

TEST_F(FileSafetyCliTest, DevicesFifosAndSymlinksKeepWhatTheyAre) {
  // A character device node made here (as root) stays one.
  const fs::path node = dir_ / "mynull";
  if (mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    CommandResult r = RunCli({"pitch", wav_, "-o", node.string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    struct stat st {};
    ASSERT_EQ(stat(node.c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
  }
  CommandResult null = RunCli({"pitch", wav_, "-o", "/dev/null"});
  EXPECT_EQ(null.exit_code, 0) << null.err;
  // A symlink is followed: the file it names is replaced, the link stays.
  fs::create_directory(dir_ / "real");
  WriteFile(dir_ / "real" / "p.csv", "old");
  fs::create_symlink("real/p.csv", dir_ / "p.csv");
  CommandResult linked = RunCli({"pitch", wav_, "-o", (dir_ / "p.csv").string()});
  ASSERT_EQ(linked.exit_code, 0) << linked.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "p.csv"));
  EXPECT_EQ(ReadFile(dir_ / "real" / "p.csv").rfind("time_s,f0_hz", 0), 0u);
  // A FIFO output is written into, not replaced.
  const fs::path fifo = dir_ / "out.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string through;
  std::thread reader([&] { through = ReadFile(fifo); });
  CommandResult piped = RunCli({"pitch", wav_, "-o", fifo.string()});
  reader.join();
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(through.rfind("time_s,f0_hz", 0), 0u);
  struct stat st {};
  ASSERT_EQ(stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // A symlink loop is called one.
  fs::create_symlink("loop2", dir_ / "loop1");
  fs::create_symlink("loop1", dir_ / "loop2");
  ExpectOneErrorLine(RunCli({"pitch", (dir_ / "loop1").string()}), "symbolic links");
}

TEST_F(FileSafetyCliTest, PipesAndStandardInputWorkAsAudio) {
  CommandResult file = RunCli({"pitch", wav_});
  ASSERT_EQ(file.exit_code, 0) << file.err;
  // A FIFO whose writer writes once: read once, never reopened (which would hang).
  const fs::path fifo = dir_ / "f.wav";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { WriteFile(fifo, original_); });
  CommandResult piped = RunCli({"pitch", fifo.string()});
  writer.join();
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.out, file.out);
  CommandResult stdin_run = testing::RunCliWithInput({"pitch", "/dev/stdin"}, wav_);
  ASSERT_EQ(stdin_run.exit_code, 0) << stdin_run.err;
  EXPECT_EQ(stdin_run.out, file.out);
  if (HaveDatabase()) {
    const std::string a = (dir_ / "a.csv").string(), b = (dir_ / "b.csv").string();
    ASSERT_EQ(RunCli({"synth", wav_, "-o", a}).exit_code, 0);
    CommandResult s = testing::RunCliWithInput({"synth", "/dev/stdin", "-o", b}, wav_);
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(ReadFile(a), ReadFile(b));
    // Variants of one piped input read the pipe once and share it.
    const fs::path variants = dir_ / "variants";
    CommandResult v = testing::RunCliWithInput(
        {"synth", "/dev/stdin", "--variants", "2", "--format", "csv", "-o", variants.string(),
         "--quiet"},
        wav_);
    ASSERT_EQ(v.exit_code, 0) << v.err;
    EXPECT_EQ(ReadFile(variants / "stdin-1.csv"), ReadFile(a));
    EXPECT_TRUE(fs::exists(variants / "stdin-2.csv"));
  }
  // Not audio through a pipe: named by the argument, not by the temporary copy.
  const fs::path text = dir_ / "t.txt";
  WriteFile(text, "not audio at all");
  ExpectOneErrorLine(testing::RunCliWithInput({"pitch", "/dev/stdin"}, text.string()),
                     "/dev/stdin: not a readable audio file");
}

TEST_F(FileSafetyCliTest, InputsAreBounded) {
  for (const char* format : {"bvh", "c3d", "arkit-csv", "motion-json"}) {
    ExpectOneErrorLine(RunCli({"import", "/dev/zero", "--format", format, "-o",
                               (dir_ / "z.csv").string()}),
                       "/dev/zero: delivers more than the limit of 1 GiB");
  }
  ExpectOneErrorLine(RunCli({"pitch", wav_, "--time-step", "1e-9"}),
                     "--time-step: '1e-9' is not a number from 0.0001 to 1");
}

TEST_F(FileSafetyCliTest, SigtermLeavesNoTemporaryFile) {
  // A render runs long enough to be interrupted while ffmpeg writes its temporary file.
  const std::string motion = (dir_ / "still.csv").string();
  std::string csv = "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n";
  for (int i = 0; i < 30 * 120; ++i) {
    csv += std::to_string(i / 30.0) + ",1,0,0,0,0,0,0\n";
  }
  WriteFile(motion, csv);
  // A temporary left by a killed run (a pid that runs nothing) is removed by the next run.
  const fs::path stale = dir_ / ".v.mp4.headmotion-4194303-7.mp4";
  WriteFile(stale, "left by SIGKILL");
  const std::string video = (dir_ / "v.mp4").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(testing::CliPath().c_str(), "headmotion", "render", motion.c_str(), "-o", video.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait (bounded) for the temporary file to appear, then interrupt.
  bool started = false;
  for (int i = 0; i < 400 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    for (const std::string& h : HiddenFiles(dir_)) started = started || h != stale.string();
  }
  EXPECT_TRUE(started);
  EXPECT_FALSE(fs::exists(stale));
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // ffmpeg is gone, not writing.
  EXPECT_TRUE(HiddenFiles(dir_).empty());
  EXPECT_FALSE(fs::exists(video));
}

TEST_F(FileSafetyCliTest, EveryErrorIsOneLineAndQuotesNoControlCharacter) {
  ExpectOneErrorLine(RunCli({"frobnicate"}), "unknown command 'frobnicate' (commands: ");
  ExpectOneErrorLine(RunCli({"pitch", (dir_ / "new\nline.wav").string()}), "new\\nline.wav");
  ExpectOneErrorLine(RunCli({"import", wav_, "--joint", "a\nb", "-o", (dir_ / "x.bvh").string()}),
                     "a\\nb");
  ExpectOneErrorLine(RunCli({"pitch", "bell\x07.wav"}), "bell\\x07.wav: no such file");
}

TEST_F(FileSafetyCliTest, NumbersAreStrictAndLimitsReadable) {
  const std::string out = (dir_ / "o.bvh").string();
  for (const char* seed : {"-1", "18446744073709551616", "1e23", "2.5", "x"}) {
    ExpectOneErrorLine(RunCli({"synth", wav_, "-o", out, "--seed", seed}),
                       "is not a whole number from 0 to 18446744073709551615");
  }
  ExpectOneErrorLine(RunCli({"synth", wav_, "-o", out, "--jobs", "-1"}),
                     "'-1' is not a whole number from 0 to 4096");
  const std::string csv = (dir_ / "p.csv").string();
  for (const char* jobs : {"-1", "4097", "1.5", "x"}) {
    ExpectOneErrorLine(RunCli({"pitch", wav_, "-o", csv, "--jobs", jobs}),
                       std::string("'") + jobs + "' is not a whole number from 0 to 4096");
    EXPECT_FALSE(fs::exists(csv)) << jobs;
  }
  CommandResult fps = RunCli({"synth", wav_, "-o", out, "--fps", "1e300"});
  ExpectOneErrorLine(fps, "'1e300' is not a number from 1 to 1000");
  EXPECT_LT(fps.err.size(), 200u);
  ExpectOneErrorLine(RunCli({"render", wav_, "-o", (dir_ / "v.mp4").string(), "--fps", "0"}),
                     "'0' is not a number from 0.1 to 1000");
  ExpectOneErrorLine(
      RunCli({"render", wav_, "-o", (dir_ / "v.mp4").string(), "--size", "100000x100000"}),
      "width and height are at most 16384");
  EXPECT_FALSE(fs::exists(out));
  if (HaveDatabase()) {
    CommandResult top = RunCli({"synth", wav_, "-o", out, "--seed", "18446744073709551615"});
    EXPECT_EQ(top.exit_code, 0) << top.err;
  }
}

}  // namespace
}  // namespace headmotion
