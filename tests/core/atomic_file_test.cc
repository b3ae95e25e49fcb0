// AtomicFile, ExternalOutput, CheckWritable and ReadFileBytes: what a target may be and what
// is never replaced (docs/files.md).
#include "headmotion/core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::HiddenFiles;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

TEST(AtomicFileTest, WritesANewFileAndLeavesNoTemporary) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "a.txt").string();
  ASSERT_TRUE(WriteFileAtomic(path, "hello").ok());
  EXPECT_EQ(ReadFile(path), "hello");
  EXPECT_TRUE(HiddenFiles(dir).empty());
}

TEST(AtomicFileTest, WithoutCommitTheTargetIsUntouchedAndTheTemporaryGone) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "a.txt").string();
  WriteFile(path, "old");
  {
    AtomicFile out;
    ASSERT_TRUE(out.Open(path).ok());
    out.stream() << "new";
    EXPECT_EQ(HiddenFiles(dir).size(), 1u);
  }
  EXPECT_EQ(ReadFile(path), "old");
  EXPECT_TRUE(HiddenFiles(dir).empty());
}

TEST(AtomicFileTest, ReplacingKeepsTheFilesMode) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "a.txt").string();
  WriteFile(path, "old");
  ASSERT_EQ(chmod(path.c_str(), 0640), 0);
  ASSERT_TRUE(WriteFileAtomic(path, "new").ok());
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(ReadFile(path), "new");
}

TEST(AtomicFileTest, AReadOnlyFileIsNeverReplaced) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "r.txt").string();
  WriteFile(path, "keep");
  ASSERT_EQ(chmod(path.c_str(), 0444), 0);
  // Refused even for root, who could write it: the mode says it is not to be replaced.
  Status written = WriteFileAtomic(path, "new");
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().ToString().find("read-only (mode 0444)"), std::string::npos)
      << written.error().ToString();
  EXPECT_FALSE(CheckWritable(path).ok());
  EXPECT_EQ(ReadFile(path), "keep");
  EXPECT_TRUE(HiddenFiles(dir).empty());
}

TEST(AtomicFileTest, ASymlinkIsFollowedAndStaysASymlink) {
  const fs::path dir = TempDir();
  fs::create_directory(dir / "real");
  const fs::path target = dir / "real" / "t.txt";
  WriteFile(target, "old");
  const fs::path link = dir / "link.txt";
  fs::create_symlink("real/t.txt", link);
  ASSERT_TRUE(WriteFileAtomic(link.string(), "new").ok());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(ReadFile(target), "new");
  // A dangling symlink creates the file it names.
  const fs::path dangling = dir / "dangling.txt";
  fs::create_symlink("real/new.txt", dangling);
  ASSERT_TRUE(WriteFileAtomic(dangling.string(), "made").ok());
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_EQ(ReadFile(dir / "real" / "new.txt"), "made");
}

TEST(AtomicFileTest, ASymlinkLoopIsNamedAsOne) {
  const fs::path dir = TempDir();
  fs::create_symlink("b", dir / "a");
  fs::create_symlink("a", dir / "b");
  Status written = WriteFileAtomic((dir / "a").string(), "x");
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().ToString().find("symbolic links"), std::string::npos)
      << written.error().ToString();
  Result<std::string> read = ReadFileBytes((dir / "a").string());
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().ToString().find("symbolic links"), std::string::npos);
}

TEST(AtomicFileTest, DevicesAndFifosAreWrittenDirectly) {
  const fs::path dir = TempDir();
  ASSERT_TRUE(WriteFileAtomic("/dev/null", "discarded").ok());
  struct stat st {};
  ASSERT_EQ(stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // A FIFO with a reader: the bytes arrive, and the FIFO stays a FIFO.
  const fs::path fifo = dir / "f";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = ReadFile(fifo); });
  ASSERT_TRUE(WriteFileAtomic(fifo.string(), "through the pipe").ok());
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  ASSERT_EQ(stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // CheckWritable never opens it (which would block without a reader).
  EXPECT_TRUE(CheckWritable(fifo.string()).ok());
}

TEST(AtomicFileTest, DirectoriesAreRefused) {
  const fs::path dir = TempDir();
  Status written = WriteFileAtomic(dir.string(), "x");
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().ToString().find("is a directory"), std::string::npos);
  EXPECT_FALSE(CheckWritable((dir / "missing" / "x.txt").string()).ok());
}

TEST(AtomicFileTest, StaleTemporariesOfDeadProcessesAreRemoved) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "o.csv").string();
  // A pid that runs no process: the largest the kernel hands out is below 2^22.
  const std::string stale = (dir / ".o.csv.headmotion-4194303-17").string();
  const std::string older = (dir / ".o.csv.tmp4194302-5").string();
  const std::string alive =
      (dir / (".o.csv.headmotion-" + std::to_string(getppid()) + "-1")).string();
  const std::string other = (dir / ".p.csv.headmotion-4194303-17").string();
  for (const std::string& p : {stale, older, alive, other}) WriteFile(p, "x");
  ASSERT_TRUE(WriteFileAtomic(path, "y").ok());
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(older));
  EXPECT_TRUE(fs::exists(alive));  // Its writer may still be at work.
  EXPECT_TRUE(fs::exists(other));  // Another target's.
  // The folder was listed for the first output: the next target's stale temporary is still
  // found, and this process's own temporaries (none left after a commit) are not listed.
  ASSERT_TRUE(WriteFileAtomic((dir / "p.csv").string(), "z").ok());
  EXPECT_FALSE(fs::exists(other));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_EQ(ReadFile(dir / "p.csv"), "z");
}

TEST(ExternalOutputTest, CommitRenamesAndAFailureLeavesNothing) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "v.mp4").string();
  {
    ExternalOutput out;
    ASSERT_TRUE(out.Open(path, ".mp4").ok());
    EXPECT_EQ(fs::path(out.temp_path()).extension(), ".mp4");
    EXPECT_EQ(fs::path(out.temp_path()).parent_path(), dir);
    WriteFile(out.temp_path(), "video");
    ASSERT_TRUE(out.Commit().ok());
  }
  EXPECT_EQ(ReadFile(path), "video");
  {
    ExternalOutput out;
    ASSERT_TRUE(out.Open(path, ".mp4").ok());
    WriteFile(out.temp_path(), "half");
  }
  EXPECT_EQ(ReadFile(path), "video");
  EXPECT_TRUE(HiddenFiles(dir).empty());
}

TEST(ReadFileBytesTest, LimitsWhatIsRead) {
  const fs::path dir = TempDir();
  const std::string path = (dir / "big.bin").string();
  WriteFile(path, std::string(2000, 'x'));
  EXPECT_TRUE(ReadFileBytes(path, 2000).ok());
  Result<std::string> over = ReadFileBytes(path, 1999);
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().ToString().find("over the limit of 1.95 KiB"), std::string::npos)
      << over.error().ToString();
  // A device without end is read up to the limit, then refused.
  Result<std::string> zero = ReadFileBytes("/dev/zero", 1 << 20);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().ToString().find("/dev/zero: delivers more than the limit of 1 MiB"),
            std::string::npos)
      << zero.error().ToString();
  Result<std::string> missing = ReadFileBytes((dir / "none").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().ToString().find("no such file"), std::string::npos);
}

}  // namespace
}  // namespace headmotion
