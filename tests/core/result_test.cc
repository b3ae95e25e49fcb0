#include "headmotion/core/result.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "support/test_support.h"

namespace headmotion {
namespace {

TEST(ErrorTest, ToStringJoinsFileLocationAndMessage) {
  Error e = MakeError(ErrorCode::kFormat, "a.bvh", "line 3, column 7", "expected a number");
  EXPECT_EQ(e.ToString(), "a.bvh: line 3, column 7: expected a number");
  EXPECT_EQ(MakeError(ErrorCode::kIo, "disk full").ToString(), "disk full");
  EXPECT_EQ(MakeError(ErrorCode::kIo, "x").InFile("f.wav").ToString(), "f.wav: x");
}

Result<int> Half(int x) {
  if (x % 2) return MakeError(ErrorCode::kInvalidArgument, "odd");
  return x / 2;
}

Status Chain(int x, int* out) {
  auto r = Half(x);
  HM_RETURN_IF_ERROR(r);
  *out = *r;
  return Status::Ok();
}

TEST(ResultTest, CarriesValueOrError) {
  int v = 0;
  EXPECT_TRUE(Chain(4, &v).ok());
  EXPECT_EQ(v, 2);
  Status s = Chain(3, &v);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "odd");
}

TEST(AtomicFileTest, NoFileUnlessCommitted) {
  auto dir = testing::TempDir();
  std::string path = (dir / "out.txt").string();
  {
    AtomicFile f;
    ASSERT_TRUE(f.Open(path).ok());
    f.stream() << "partial";
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  ASSERT_TRUE(WriteFileAtomic(path, "complete").ok());
  EXPECT_EQ(testing::ReadFile(path), "complete");
}

TEST(AtomicFileTest, MissingFolderAndDirectoryTargetFail) {
  auto dir = testing::TempDir();
  Status s = WriteFileAtomic((dir / "no" / "such" / "x.csv").string(), "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().ToString().find("does not exist"), std::string::npos);
  Status d = WriteFileAtomic(dir.string(), "x");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().ToString().find("directory"), std::string::npos);
}

TEST(AtomicFileTest, CheckWritableFailsAsOpenWouldAndLeavesNothing) {
  auto dir = testing::TempDir();
  EXPECT_TRUE(CheckWritable((dir / "out.bvh").string()).ok());
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  Status missing = CheckWritable((dir / "no" / "out.bvh").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "no" / "out.bvh").string());
  EXPECT_NE(missing.error().message.find("does not exist"), std::string::npos);
  Status directory = CheckWritable(dir.string());
  ASSERT_FALSE(directory.ok());
  EXPECT_NE(directory.error().message.find("directory"), std::string::npos);
  if (geteuid() != 0) {  // root writes anywhere
    std::filesystem::create_directory(dir / "locked");
    std::filesystem::permissions(
        dir / "locked", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    Status locked = CheckWritable((dir / "locked" / "out.bvh").string());
    EXPECT_FALSE(locked.ok());
    std::filesystem::permissions(dir / "locked", std::filesystem::perms::owner_all);
  }
  EXPECT_TRUE(CheckWritable("-").ok());
}

TEST(TextTest, ParsesNumbersStrictly) {
  EXPECT_EQ(ParseDouble(" 1.5 "), 1.5);
  EXPECT_EQ(ParseDouble("-2e3"), -2000.0);
  EXPECT_FALSE(ParseDouble("1.5x").has_value());
  EXPECT_FALSE(ParseDouble("nan").has_value());
  EXPECT_FALSE(ParseDouble("").has_value());
  EXPECT_EQ(ParseInt("42"), 42);
  EXPECT_FALSE(ParseInt("4.2").has_value());
  EXPECT_FALSE(ParseInt("99999999999999999999").has_value());
  auto parts = Split("a,b,,c", ',');
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[2], "");
}

}  // namespace
}  // namespace headmotion

namespace headmotion {
namespace {

TEST(TextTest, FormatDoubleMatchesPrintfG) {
  for (double v :
       {0.0, 1.0, -2.5, 0.1, 1e-5, 123456789.0, 0.008333333333333333, 1e300, -7.25e-12}) {
    for (int digits : {1, 6, 9, 17}) {
      char expected[64];
      std::snprintf(expected, sizeof expected, "%.*g", digits, v);
      EXPECT_EQ(FormatDouble(v, digits), expected) << v << " " << digits;
    }
  }
}

}  // namespace
}  // namespace headmotion
