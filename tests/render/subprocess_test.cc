// The child process behind the video writer (render/subprocess.h), driven through /bin/sh:
// finding programs (core FindProgram), feeding standard input, collecting standard error, exit
// codes and signals, and every way a child can misbehave (exits early, stops reading, never exits,
// leaves a grandchild) ending in an error with no process left behind.
#include "render/subprocess.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "headmotion/core/child_process.h"
#include "support/test_support.h"

namespace headmotion::render {
namespace {

namespace fs = std::filesystem;

using headmotion::testing::NoChildProcesses;

// Starts `sh -c script`.
Status StartShell(Subprocess& child, const std::string& script) {
  return child.Start("/bin/sh", {"-c", script});
}

// Starts `sh -c script` and writes it 8 MiB, more than a child that does not read can take
// in; the message of the write's error (kIo), empty when the write succeeded.
std::string FailedWriteMessage(Subprocess& child, const std::string& script, double timeout_s) {
  EXPECT_TRUE(StartShell(child, script).ok());
  const std::vector<char> data(8 * 1024 * 1024, 'x');
  Status written = child.Write(data.data(), data.size(), timeout_s);
  EXPECT_FALSE(written.ok());
  if (written.ok()) return "";
  EXPECT_EQ(written.error().code, ErrorCode::kIo);
  return written.error().message;
}

TEST(FindProgram, SearchesPathForBareNames) {
  Result<std::string> sh = FindProgram("sh");
  ASSERT_TRUE(sh.ok()) << sh.error().ToString();
  EXPECT_EQ(fs::path(*sh).filename(), "sh");
  EXPECT_EQ(access(sh->c_str(), X_OK), 0);
  Result<std::string> none = FindProgram("headmotion-no-such-program");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::kNotFound);
  EXPECT_NE(none.error().message.find("'headmotion-no-such-program' not found on PATH"),
            std::string::npos);
  Result<std::string> empty = FindProgram("");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, ErrorCode::kInvalidArgument);
}

TEST(FindProgram, FollowsPathInOrder) {
  const fs::path dir = headmotion::testing::TempDir();
  for (const char* sub : {"first", "second"}) {
    fs::create_directories(dir / sub);
    headmotion::testing::WriteFile(dir / sub / "tool", "#!/bin/sh\n");
  }
  fs::permissions(dir / "second" / "tool", fs::perms::owner_all);  // "first/tool" is not +x.
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH",
           ((dir / "missing").string() + ":" + (dir / "first").string() + ":" +
            (dir / "second").string())
               .c_str(),
           1);
  Result<std::string> found = FindProgram("tool");
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_TRUE(found.ok()) << found.error().ToString();
  EXPECT_EQ(*found, (dir / "second" / "tool").string());
}

TEST(FindProgram, APathIsTakenAsItIsWhenExecutable) {
  EXPECT_EQ(*FindProgram("/bin/sh"), "/bin/sh");
  const fs::path plain = headmotion::testing::TempDir() / "plain";
  headmotion::testing::WriteFile(plain, "data");
  Result<std::string> r = FindProgram(plain.string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(r.error().file, plain.string());
}

TEST(Subprocess, FeedsStandardInputAndCollectsStandardError) {
  Subprocess child;
  // Standard output goes to /dev/null; only standard error comes back.
  ASSERT_TRUE(StartShell(child, "echo ignored; wc -c >&2").ok());
  const std::vector<char> data(3 * 1024 * 1024, 'x');  // Far more than a socket buffer.
  ASSERT_TRUE(child.Write(data.data(), data.size(), 30.0).ok());
  ASSERT_TRUE(child.Write("tail", 4, 30.0).ok());
  Result<int> code = child.Finish(30.0);
  ASSERT_TRUE(code.ok()) << code.error().ToString();
  EXPECT_EQ(*code, 0);
  EXPECT_EQ(std::stoll(child.error_output()), static_cast<long long>(data.size() + 4));
  EXPECT_EQ(child.error_output().find("ignored"), std::string::npos);
  EXPECT_TRUE(NoChildProcesses());
  // Input is closed once finished.
  Status late = child.Write("x", 1, 1.0);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().code, ErrorCode::kIo);
}

TEST(Subprocess, ExitCodesAndSignalsAreReported) {
  struct Case {
    const char* script;
    int code;
  };
  for (const Case& c : {Case{"exit 0", 0}, Case{"exit 3", 3}, Case{"kill -9 $$", 128 + 9},
                        Case{"kill -TERM $$", 128 + 15}}) {
    SCOPED_TRACE(c.script);
    Subprocess child;
    ASSERT_TRUE(StartShell(child, c.script).ok());
    Result<int> code = child.Finish(30.0);
    ASSERT_TRUE(code.ok()) << code.error().ToString();
    EXPECT_EQ(*code, c.code);
  }
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, AChildThatExitsEarlyFailsTheWriteWithoutSigpipe) {
  Subprocess child;
  // And this process is still alive afterwards: no SIGPIPE.
  const std::string message = FailedWriteMessage(child, "echo 'Unknown encoder' >&2; exit 1", 30.0);
  EXPECT_NE(message.find("stopped reading"), std::string::npos) << message;
  Result<int> code = child.Finish(30.0);
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(*code, 1);
  EXPECT_EQ(child.LastErrorLine(), "Unknown encoder");
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, AChildThatStopsReadingIsAStall) {
  Subprocess child;
  const std::string message = FailedWriteMessage(child, "sleep 30", 0.2);
  EXPECT_NE(message.find("read nothing for 0.2 s (stalled)"), std::string::npos) << message;
  child.Kill();
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, AChildThatNeverExitsIsKilledWithWhatItStarted) {
  Subprocess child;
  // The grandchild holds standard error open: only killing the group ends the read.
  ASSERT_TRUE(StartShell(child, "sleep 30 & wait").ok());
  Result<int> code = child.Finish(0.2);
  ASSERT_FALSE(code.ok());
  EXPECT_EQ(code.error().code, ErrorCode::kIo);
  EXPECT_NE(code.error().message.find("did not finish within 0.2 s"), std::string::npos);
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, TheDestructorKillsAndReapsARunningChild) {
  {
    Subprocess child;
    ASSERT_TRUE(StartShell(child, "sleep 30").ok());
  }
  EXPECT_TRUE(NoChildProcesses());
  { Subprocess never_started; }
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, AProgramThatCannotStartIsAnError) {
  const fs::path missing = headmotion::testing::TempDir() / "no-such-encoder";
  Subprocess child;
  Status started = child.Start(missing.string(), {"-y"});
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.error().code, ErrorCode::kIo);
  EXPECT_EQ(started.error().file, missing.string());
  EXPECT_NE(started.error().message.find("cannot start"), std::string::npos);
  EXPECT_TRUE(NoChildProcesses());
}

TEST(Subprocess, LastErrorLineSkipsBlankLines) {
  Subprocess child;
  ASSERT_TRUE(StartShell(child, "printf 'first\\n  second line \\r\\n\\n   \\n' >&2").ok());
  ASSERT_TRUE(child.Finish(30.0).ok());
  EXPECT_EQ(child.LastErrorLine(), "second line");
  Subprocess quiet;
  ASSERT_TRUE(StartShell(quiet, "exit 0").ok());
  ASSERT_TRUE(quiet.Finish(30.0).ok());
  EXPECT_EQ(quiet.error_output(), "");
  EXPECT_EQ(quiet.LastErrorLine(), "");
}

TEST(Subprocess, ChattyChildrenKeepOnlyTheEndOfTheirErrorOutput) {
  Subprocess child;
  // 1 MiB on standard error, more than any pipe holds, while this process writes nothing.
  ASSERT_TRUE(
      StartShell(child, "head -c 1048576 /dev/zero | tr '\\000' x >&2; echo ' last' >&2").ok());
  Result<int> code = child.Finish(30.0);
  ASSERT_TRUE(code.ok()) << code.error().ToString();
  EXPECT_EQ(*code, 0);
  EXPECT_GE(child.error_output().size(), 64u * 1024);
  EXPECT_LE(child.error_output().size(), 2u * 64 * 1024);
  EXPECT_EQ(child.error_output().substr(child.error_output().size() - 6), " last\n");
  EXPECT_EQ(child.LastErrorLine().substr(child.LastErrorLine().size() - 5), " last");
}

}  // namespace
}  // namespace headmotion::render
