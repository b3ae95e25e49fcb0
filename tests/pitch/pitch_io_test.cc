#include "headmotion/pitch/pitch_io.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "headmotion/core/text.h"
#include "support/test_support.h"

namespace headmotion::pitch {
namespace {

PitchTrack SmallTrack() {
  PitchTrack t;
  t.sample_rate = 16000;
  t.duration_s = 0.1;
  t.grid = {3, 0.025, 0.025};
  t.frames = {{0.025, 0.0, 0.31, 40.5}, {0.05, 121.25, 0.93, 65.0}, {0.075, 123.5, 0.91, 64.0}};
  return t;
}

TEST(PitchIoTest, CsvHasTheContractHeaderAndOneRowPerFrame) {
  std::ostringstream out;
  WriteCsv(SmallTrack(), out);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,f0_hz,strength,intensity_db");
  std::getline(in, line);
  auto cells = Split(line, ',');
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(*ParseDouble(cells[0]), 0.025);
  EXPECT_EQ(*ParseDouble(cells[1]), 0.0);
  std::getline(in, line);
  EXPECT_EQ(*ParseDouble(Split(line, ',')[1]), 121.25);
  int rows = 2;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
}

TEST(PitchIoTest, JsonCarriesFramesAndParameters) {
  std::ostringstream out;
  WriteJson(SmallTrack(), "x.wav", out);
  auto j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["format"], "headmotion-pitch");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["frames"]["f0_hz"].size(), 3u);
  EXPECT_EQ(j["frames"]["f0_hz"][1], 121.25);
  EXPECT_EQ(j["params"]["floor_hz"], 75.0);
}

TEST(PitchIoTest, PitchTierListsVoicedFramesOnly) {
  std::ostringstream out;
  WritePitchTier(SmallTrack(), out);
  std::string s = out.str();
  EXPECT_EQ(s.rfind("File type = \"ooTextFile\"\nObject class = \"PitchTier\"\n", 0), 0u);
  EXPECT_NE(s.find("points: size = 2"), std::string::npos);
  EXPECT_NE(s.find("points [2]:\n    number = 0.075 \n    value = 123.5 \n"), std::string::npos);
  EXPECT_EQ(s.find("points [3]"), std::string::npos);
}

TEST(PitchIoTest, FileWriteIsAtomicAndFormatsParse) {
  auto dir = testing::TempDir();
  EXPECT_FALSE(ParsePitchFormat("xml").ok());
  ASSERT_TRUE(WritePitchFile(SmallTrack(), (dir / "p.csv").string(), PitchFormat::kCsv).ok());
  EXPECT_FALSE(
      WritePitchFile(SmallTrack(), (dir / "no" / "p.csv").string(), PitchFormat::kCsv).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "no"));
}

}  // namespace
}  // namespace headmotion::pitch
