// CheckDistinctFiles, ResolveWriteTarget, ReadableInput and the interrupt cleanup.
#include "headmotion/core/file_safety.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <thread>

#include "headmotion/core/text.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

TEST(CheckDistinctFilesTest, AnOutputThatIsAnInputIsRefusedHoweverSpelt) {
  const fs::path dir = TempDir();
  const std::string in = (dir / "in.wav").string();
  WriteFile(in, "RIFF");
  fs::create_symlink("in.wav", dir / "link.wav");
  fs::create_hard_link(in, dir / "hard.wav");
  const std::string spellings[] = {in, (dir / "." / "in.wav").string(),
                                   (dir / "link.wav").string(), (dir / "hard.wav").string(),
                                   (dir / ".." / dir.filename() / "in.wav").string()};
  for (const std::string& out : spellings) {
    Status s = CheckDistinctFiles({{in, "the audio input", false}, {out, "the --explain output", true}});
    ASSERT_FALSE(s.ok()) << out;
    EXPECT_EQ(s.error().file, out);
    EXPECT_NE(s.error().message.find("the --explain output is the same file as the audio input"),
              std::string::npos)
        << s.error().ToString();
  }
}

TEST(CheckDistinctFilesTest, TwoOutputsNamingOneNewFileAreRefused) {
  const fs::path dir = TempDir();
  const std::string a = (dir / "m.json").string();
  const std::string b = (dir / "sub" / ".." / "m.json").string();
  fs::create_directory(dir / "sub");
  Status s = CheckDistinctFiles({{a, "the motion output", true}, {b, "the --explain output", true}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("give each output its own file"), std::string::npos);
  // A dangling symlink and the file it would create are one file too.
  fs::create_symlink("m2.json", dir / "ln.json");
  EXPECT_FALSE(CheckDistinctFiles({{(dir / "m2.json").string(), "a", true},
                                   {(dir / "ln.json").string(), "b", true}})
                   .ok());
}

TEST(CheckDistinctFilesTest, DistinctFilesDevicesAndStdioPass) {
  const fs::path dir = TempDir();
  WriteFile(dir / "in.wav", "x");
  EXPECT_TRUE(CheckDistinctFiles({{(dir / "in.wav").string(), "in", false},
                                  {(dir / "out.bvh").string(), "out", true},
                                  {(dir / "out.json").string(), "explain", true}})
                  .ok());
  EXPECT_TRUE(CheckDistinctFiles({{"/dev/null", "a", true}, {"/dev/null", "b", true}}).ok());
  EXPECT_TRUE(CheckDistinctFiles({{"-", "a", false}, {"-", "b", true}}).ok());
  // Two inputs may be one file.
  EXPECT_TRUE(CheckDistinctFiles({{(dir / "in.wav").string(), "a", false},
                                  {(dir / "in.wav").string(), "b", false}})
                  .ok());
}

TEST(ResolveWriteTargetTest, FollowsRelativeAndAbsoluteLinks) {
  const fs::path dir = TempDir();
  fs::create_directory(dir / "d");
  fs::create_symlink("d/x", dir / "rel");
  fs::create_symlink(dir / "rel", dir / "abs");
  Result<std::string> r = ResolveWriteTarget((dir / "abs").string());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(fs::path(*r).lexically_normal(), (dir / "d" / "x").lexically_normal());
  fs::create_symlink("self", dir / "self");
  EXPECT_FALSE(ResolveWriteTarget((dir / "self").string()).ok());
}

TEST(ReadableInputTest, ARegularFileIsUsedAsItIs) {
  const fs::path dir = TempDir();
  WriteFile(dir / "a.wav", "bytes");
  Result<ReadableInput> in = ReadableInput::Open((dir / "a.wav").string(), 100);
  ASSERT_TRUE(in.ok());
  EXPECT_FALSE(in->spooled());
  EXPECT_EQ(in->path(), (dir / "a.wav").string());
}

TEST(ReadableInputTest, AFifoIsReadOnceIntoATemporaryFileRemovedAfterwards) {
  const fs::path dir = TempDir();
  const fs::path fifo = dir / "f.wav";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { WriteFile(fifo, "streamed bytes"); });
  std::string spool;
  {
    Result<ReadableInput> in = ReadableInput::Open(fifo.string(), 100);
    writer.join();
    ASSERT_TRUE(in.ok()) << in.error().ToString();
    EXPECT_TRUE(in->spooled());
    spool = in->path();
    EXPECT_EQ(ReadFile(spool), "streamed bytes");
    EXPECT_EQ(ReadFile(spool), "streamed bytes");  // As often as needed.
    Error e = in->Attribute(MakeError(ErrorCode::kFormat, spool, "", "bad header in " + spool));
    EXPECT_EQ(e.ToString(), fifo.string() + ": bad header in " + fifo.string());
  }
  EXPECT_FALSE(fs::exists(spool));
}

TEST(ReadableInputTest, AStreamOverTheLimitIsRefused) {
  Result<ReadableInput> in = ReadableInput::Open("/dev/zero", 1 << 16);
  ASSERT_FALSE(in.ok());
  EXPECT_NE(in.error().ToString().find("more than the limit of 64 KiB"), std::string::npos)
      << in.error().ToString();
  Result<ReadableInput> missing = ReadableInput::Open("/nonexistent/x.wav", 1 << 16);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().ToString().find("no such file"), std::string::npos);
}

TEST(InterruptCleanupTest, SigtermRemovesRegisteredTemporariesAndEndsByTheSignal) {
  const fs::path dir = TempDir();
  const std::string temp = (dir / ".t.tmp").string();
  const std::string kept = (dir / "kept").string();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallInterruptCleanup();
    WriteFile(temp, "partial");
    WriteFile(kept, "kept");
    RemoveOnInterrupt remove(temp);
    {
      RemoveOnInterrupt released(kept);
    }  // Released: left alone.
    kill(getpid(), SIGTERM);
    _exit(0);  // Not reached: the handler ends the process by the signal.
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(fs::exists(kept));
}

TEST(TextTest, EscapeForTerminalKeepsOneLine) {
  EXPECT_EQ(EscapeForTerminal("a\nb\tc\x1b[31m\x07"), "a\\nb\\tc\\x1b[31m\\x07");
  EXPECT_EQ(EscapeForTerminal(std::string("nul\0x", 5)), "nul\\x00x");
  EXPECT_EQ(EscapeForTerminal("Jos\xc3\xa9 \xff"), "Jos\xc3\xa9 \\xff");  // UTF-8 kept.
  EXPECT_EQ(MakeError(ErrorCode::kFormat, "f\nx", "line 2", "bad\rname").ToString(),
            "f\\nx: line 2: bad\\rname");
}

}  // namespace
}  // namespace headmotion
