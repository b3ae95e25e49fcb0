#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "headmotion/live/player.h"

namespace headmotion::live {
namespace {

motion::HeadTrack Track(int frames, double fps) {
  motion::HeadTrack track;
  track.fps = fps;
  track.start_time_s = 0.5;
  for (int i = 0; i < frames; ++i) {
    track.rotations.push_back(motion::FromYawPitchRoll({0.01 * i, 0.0, 0.0}));
  }
  return track;
}

std::vector<nlohmann::json> Lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

TEST(PlayTrack, SendsEveryValidFrameInOrderWithMediaTimes) {
  motion::HeadTrack track = Track(20, 100.0);
  track.valid.assign(20, 1);
  track.valid[7] = 0;
  std::ostringstream out;
  SenderOptions options;
  options.out = &out;
  Result<SenderSet> set = SenderSet::Open({"jsonl:-"}, options);
  ASSERT_TRUE(set);
  PlayOptions play;
  play.speed = 4.0;
  Result<PlayReport> report = PlayTrack(track, *set, play);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->poses, 19);
  EXPECT_EQ(report->loops, 1);
  EXPECT_FALSE(report->stopped);
  EXPECT_NEAR(report->media_s, 0.2, 1e-12);
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 19u);
  EXPECT_NEAR(lines[0].at("time_s").get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(lines[7].at("time_s").get<double>(), 0.58, 1e-12);  // Frame 7 is skipped.
  EXPECT_EQ(set->Close().at(0).sent, 19);
}

TEST(PlayTrack, LoopsUntilStoppedWithTimesRunningOn) {
  motion::HeadTrack track = Track(5, 100.0);
  std::ostringstream out;
  SenderOptions options;
  options.out = &out;
  Result<SenderSet> set = SenderSet::Open({"jsonl:-"}, options);
  ASSERT_TRUE(set);
  std::atomic<bool> stop{false};
  PlayOptions play;
  play.loop = true;
  play.speed = 2.0;
  play.stop = &stop;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    stop = true;
  });
  Result<PlayReport> report = PlayTrack(track, *set, play);
  stopper.join();
  ASSERT_TRUE(report);
  EXPECT_TRUE(report->stopped);
  EXPECT_GE(report->loops, 2);
  set->Close();
  const auto lines = Lines(out.str());
  ASSERT_GE(lines.size(), 6u);
  // The second loop continues the media timeline: frame 0 again, one duration later.
  EXPECT_NEAR(lines[5].at("time_s").get<double>(), 0.55, 1e-12);
  EXPECT_NEAR(lines[5].at("yaw_deg").get<double>(), 0.0, 1e-9);
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_GT(lines[i].at("time_s").get<double>(), lines[i - 1].at("time_s").get<double>());
  }
}

TEST(PlayTrack, RefusesBadSpeedAndInvalidTrack) {
  Result<SenderSet> set = SenderSet::Open({"jsonl:-"}, SenderOptions{});
  ASSERT_TRUE(set);
  PlayOptions play;
  play.speed = 0.0;
  EXPECT_FALSE(PlayTrack(Track(3, 30.0), *set, play));
  play.speed = 1.0;
  EXPECT_FALSE(PlayTrack(Track(3, 0.0), *set, play));
  EXPECT_EQ(set->Close().at(0).sent, 0);
}

}  // namespace
}  // namespace headmotion::live
