// `headmotion play`: a short track through the CLI to loopback receivers, bad URLs and ports,
// WebSocket clients that stall or disconnect, and SIGINT.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "headmotion/motion/export.h"
#include "headmotion/motion/import.h"
#include "headmotion/motion/rig.h"
#include "live/receivers.h"
#include "support/test_support.h"

extern char** environ;

namespace headmotion {
namespace {

using testing::CommandResult;
using testing::RunCli;
using testing::TempDir;
using testing::UdpReceiver;

// A track turning left at one degree per frame, in `dir` (TempDir() empties the test's folder
// on every call, so each test calls it once).
std::string WriteTrack(const std::filesystem::path& dir, const std::string& name, int frames,
                       double fps) {
  motion::HeadTrack track;
  track.fps = fps;
  for (int i = 0; i < frames; ++i) {
    track.rotations.push_back(motion::FromYawPitchRoll({i * 3.14159265358979 / 180.0, 0, 0}));
  }
  const std::string path = (dir / name).string();
  EXPECT_TRUE(motion::WriteHeadTrack(track, path).ok());
  return path;
}

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(PlayCli, StreamsToUdpAndJsonlFile) {
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "turn.csv", 30, 60.0);
  UdpReceiver receiver;
  const std::string jsonl = (dir / "poses.jsonl").string();
  const std::string url = "opentrack://127.0.0.1:" + std::to_string(receiver.port());
  CommandResult r =
      RunCli({"play", track, "--speed", "4", "--send", url, "--send", "jsonl:" + jsonl});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(url + ": sent 30, dropped 0"), std::string::npos) << r.err;
  const auto datagrams = receiver.ReceiveAll(1000, 200, 100);
  ASSERT_EQ(datagrams.size(), 30u);
  for (size_t i = 0; i < datagrams.size(); ++i) {
    auto v = testing::ParseOpenTrack(datagrams[i]);
    ASSERT_TRUE(v);
    EXPECT_NEAR(v->yaw, -static_cast<double>(i), 1e-6);  // Left turns are negative in opentrack.
  }
  const std::string text = testing::ReadFile(jsonl);
  EXPECT_EQ(Lines(text), 30);
  EXPECT_NEAR(nlohmann::json::parse(text.substr(0, text.find('\n'))).at("yaw_deg").get<double>(),
              0.0, 1e-9);
}

// A real capture (BEAT2 SMPL-X, 1906 frames at 30 fps) played 100 times faster: every frame
// reaches the receiver as the head track `import` reads, in order.
TEST(PlayCli, RealCaptureReachesVmcReceiverFrameByFrame) {
  if (!testing::HaveShared()) GTEST_SKIP() << "no shared data";
  const std::string take = testing::SharedPath("corpus/beat2/2_scott_0_1_1.npz");
  const std::filesystem::path dir = TempDir();
  const std::string csv = (dir / "take.csv").string();
  ASSERT_EQ(RunCli({"import", take, "-o", csv}).exit_code, 0);
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(csv, motion::ImportOptions{});
  ASSERT_TRUE(track);
  UdpReceiver receiver;
  const std::string url = "vmc://127.0.0.1:" + std::to_string(receiver.port());
  CommandResult r = RunCli({"play", take, "--speed", "100", "--send", url});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto datagrams = receiver.ReceiveAll(1000, 300, 4000);
  ASSERT_EQ(static_cast<int64_t>(datagrams.size()), track->size());
  double worst = 0.0;
  for (size_t i = 0; i < datagrams.size(); ++i) {
    auto packet = testing::ParseOsc(datagrams[i]);
    ASSERT_TRUE(packet);
    const testing::OscMessage* head = packet->Find("/VMC/Ext/Bone/Pos");
    ASSERT_NE(head, nullptr);
    // Back from Unity's frame: (qx, qy, qz, qw) = (x, -y, -z, w).
    const Eigen::Quaterniond sent(head->f(7), head->f(4), -head->f(5), -head->f(6));
    worst = std::max(worst, sent.angularDistance(track->rotations[i]));
  }
  EXPECT_LT(worst, 1e-6);  // float32 on the wire
}

TEST(PlayCli, WithoutSendWritesJsonLinesToStdout) {
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "short.csv", 5, 100.0);
  CommandResult r = RunCli({"play", track});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out), 5);
  const nlohmann::json last = nlohmann::json::parse(r.out.substr(r.out.rfind('{')));
  EXPECT_NEAR(last.at("yaw_deg").get<double>(), 4.0, 1e-9);
  EXPECT_NEAR(last.at("time_s").get<double>(), 0.04, 1e-12);
}

// --target-rig: each pose also carries the rig's head and neck bones' local rotations.
TEST(PlayCli, TargetRigAddsTheBonesLocalRotations) {
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "short.csv", 5, 100.0);
  const std::string rig = (dir / "rig.gltf").string();
  testing::WriteFile(rig, R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
    "nodes":[{"name":"Neck","children":[1],"rotation":[0,0,0.7071067811865476,0.7071067811865476]},
             {"name":"Head","translation":[0,0.1,0],"rotation":[0.5,0.5,0.5,0.5]}]})");
  CommandResult r = RunCli({"play", track, "--target-rig", rig, "--neck-share", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Lines(r.out), 5);
  Result<motion::Rig> read = motion::ReadRig(rig);
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  motion::RetargetOptions options;
  options.neck_share = 0.5;
  Result<motion::RetargetSetup> setup = motion::ResolveRetarget(*read, options);
  ASSERT_TRUE(setup.ok());
  const nlohmann::json last =
      nlohmann::json::parse(r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1));
  const motion::RigPose pose = motion::RetargetPose(
      *setup, *read, motion::FromYawPitchRoll({4 * 3.14159265358979 / 180, 0, 0}));
  for (const auto& [name, expected] :
       {std::pair{"Head", pose.head_local}, std::pair{"Neck", pose.neck_local}}) {
    const nlohmann::json& q = last.at("bones").at(name);
    EXPECT_LT(Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                 q[3].get<double>())
                  .angularDistance(expected),
              1e-9)
        << name;
  }
  CommandResult lone = RunCli({"play", track, "--neck-share", "0.5"});
  EXPECT_NE(lone.exit_code, 0);
  EXPECT_NE(lone.err.find("need --target-rig"), std::string::npos) << lone.err;
  EXPECT_EQ(lone.out, "");
}

// One bad --send per case: one line on stderr, a non-zero exit, nothing sent or written.
TEST(PlayCli, RefusesBadUrlsAndPortsBeforeAnyWork) {
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "bad.csv", 5, 100.0);
  const int listening = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(listening, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  ASSERT_EQ(listen(listening, 1), 0);
  socklen_t n = sizeof(a);
  getsockname(listening, reinterpret_cast<sockaddr*>(&a), &n);
  const std::string busy = "ws://127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  const std::pair<std::string, std::string> cases[] = {
      {"vmc:/127.0.0.1", "not a URL"},
      {"rtp://127.0.0.1:5004", "unknown scheme"},
      {"opentrack://127.0.0.1:70000", "out of range"},
      {"vmc://127.0.0.1:0", "out of range"},
      {"ws://127.0.0.1", "name the port"},
      {busy, "cannot listen"},
  };
  for (const auto& [url, reason] : cases) {
    CommandResult r = RunCli({"play", track, "--send", "jsonl:-", "--send", url});
    EXPECT_NE(r.exit_code, 0) << url;
    EXPECT_EQ(r.out, "") << url;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("headmotion: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  }
  close(listening);
  CommandResult missing = RunCli({"play", (dir / "none.csv").string(), "--send", busy});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_EQ(Lines(missing.err), 1) << missing.err;
}

TEST(PlayCli, StalledAndDisconnectingWebSocketClientsNeverSlowTheStream) {
  const int frames = 400;
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "long.csv", frames, 200.0);  // 2 s
  UdpReceiver receiver;
  const int port = testing::FreeTcpPort();
  CommandResult r;
  std::thread play([&] {
    r = RunCli({"play", track, "--send", "ws://127.0.0.1:" + std::to_string(port), "--send",
                "opentrack://127.0.0.1:" + std::to_string(receiver.port())});
  });
  // The server comes up within a moment; connect as soon as it does (bounded retries).
  std::unique_ptr<testing::WebSocketClient> stalled, leaving;
  for (int i = 0; i < 200 && !(stalled && stalled->upgraded()); ++i) {
    stalled = std::make_unique<testing::WebSocketClient>(port, 2048);
    if (!stalled->upgraded()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(stalled && stalled->upgraded());
  leaving = std::make_unique<testing::WebSocketClient>(port);
  ASSERT_TRUE(leaving->upgraded());
  ASSERT_TRUE(leaving->ReadText(2000));  // hello
  ASSERT_TRUE(leaving->ReadText(2000));  // a pose
  leaving->Disconnect();
  const auto datagrams = receiver.ReceiveAll(3000, 1000, 2 * frames);
  play.join();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(datagrams.size(), static_cast<size_t>(frames));  // Every pose reached UDP.
  EXPECT_NE(r.err.find("clients 2"), std::string::npos) << r.err;
  const size_t at = r.err.find("ws://127.0.0.1:" + std::to_string(port) + ": sent ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const size_t dropped_at = r.err.find("dropped ", at);
  ASSERT_NE(dropped_at, std::string::npos);
  EXPECT_GT(std::stoi(r.err.substr(dropped_at + 8)), 50) << r.err;  // The stalled client's.
}

TEST(PlayCli, SigintStopsCleanlyWithCounts) {
  const std::filesystem::path dir = TempDir();
  const std::string track = WriteTrack(dir, "loop.csv", 50, 100.0);
  const std::string err_path = (dir / "err.txt").string();
  UdpReceiver receiver;
  const std::string url = "vmc://127.0.0.1:" + std::to_string(receiver.port());
  const std::string cli = testing::CliPath();
  std::vector<std::string> args = {cli, "play", track, "--loop", "--send", url};
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, cli.c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Wait for the first poses (the command is running its loop), then interrupt.
  ASSERT_TRUE(receiver.Receive(5000).has_value());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // Past one loop of 0.5 s.
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string err = testing::ReadFile(err_path);
  EXPECT_NE(err.find("stopped by a signal"), std::string::npos) << err;
  EXPECT_NE(err.find("loops)"), std::string::npos) << err;
  EXPECT_NE(err.find(url + ": sent "), std::string::npos) << err;
  // Every pose is a VMC bundle with the head bone.
  auto datagram = receiver.Receive(1000);
  ASSERT_TRUE(datagram);
  auto packet = testing::ParseOsc(*datagram);
  ASSERT_TRUE(packet);
  EXPECT_NE(packet->Find("/VMC/Ext/Bone/Pos"), nullptr);
}

}  // namespace
}  // namespace headmotion
