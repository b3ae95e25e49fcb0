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

TEST(PitchIoTest, CsvOfALongTrackHasEveryRowInOrder) {
  // More frames than the writer formats at once (on the threads, in blocks): every row once,
  // in order, each as a row of its own would be written.
  PitchTrack t;
  t.sample_rate = 16000;
  for (int k = 0; k < 150001; ++k) {
    t.frames.push_back({0.01 * k, k % 7 == 0 ? 0.0 : 80.0 + 0.001 * k, 0.5f + 1e-6f * (k % 1000),
                        static_cast<float>(k % 90)});
  }
  std::ostringstream out;
  WriteCsv(t, out);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,f0_hz,strength,intensity_db");
  size_t k = 0;
  for (; std::getline(in, line); ++k) {
    ASSERT_LT(k, t.frames.size());
    const PitchFrame& f = t.frames[k];
    ASSERT_EQ(line, FormatDouble(f.time_s, 10) + "," + FormatDouble(f.f0_hz, 8) + "," +
                        FormatDouble(f.strength, 6) + "," + FormatDouble(f.intensity_db, 6))
        << k;
  }
  EXPECT_EQ(k, t.frames.size());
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
