// The ws:// sender: a loopback server, read by the test's own WebSocket client; clients that
// stall or disconnect never hold the stream back, their losses are counted.
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <thread>

#include "headmotion/live/sender.h"
#include "live/receivers.h"
#include "support/test_support.h"

namespace headmotion::live {
namespace {

using testing::WebSocketClient;

struct Server {
  SenderSet set;
  int port = 0;
};

Server OpenServer(const std::string& audio = "", size_t queue = 32) {
  SenderOptions options;
  options.audio_path = audio;
  options.websocket_queue = queue;
  std::string address;
  options.on_listening = [&](const std::string& a) { address = a; };
  Result<SenderSet> set = SenderSet::Open({"ws://127.0.0.1:0"}, options);
  EXPECT_TRUE(set) << (set ? "" : set.error().ToString());
  Server server{std::move(*set), 0};
  const std::string prefix = "ws://127.0.0.1:";
  EXPECT_EQ(address.rfind(prefix, 0), 0u) << address;
  server.port = std::stoi(address.substr(prefix.size()));
  return server;
}

Pose YawPose(double yaw_deg, double time_s) {
  Pose pose;
  pose.time_s = time_s;
  pose.rotation = motion::FromYawPitchRoll({yaw_deg * 3.14159265358979 / 180.0, 0.0, 0.0});
  return pose;
}

TEST(WebSocketSender, HelloThenPosesThenEnd) {
  Server server = OpenServer();
  WebSocketClient client(server.port);
  ASSERT_TRUE(client.upgraded());
  std::optional<std::string> hello = client.ReadText(2000);
  ASSERT_TRUE(hello);
  const nlohmann::json h = nlohmann::json::parse(*hello);
  EXPECT_EQ(h.at("type"), "hello");
  EXPECT_TRUE(h.at("audio").is_null());
  for (int i = 0; i < 3; ++i) server.set.Send(YawPose(10.0 * i, 0.1 * i));
  for (int i = 0; i < 3; ++i) {
    std::optional<std::string> text = client.ReadText(2000);
    ASSERT_TRUE(text);
    const nlohmann::json j = nlohmann::json::parse(*text);
    EXPECT_EQ(j.at("type"), "pose");
    EXPECT_NEAR(j.at("time_s").get<double>(), 0.1 * i, 1e-12);
    EXPECT_NEAR(j.at("yaw_deg").get<double>(), 10.0 * i, 1e-9);
    EXPECT_GT(j.at("sent_unix_ms").get<double>(), 1.6e12);
  }
  std::thread closer([&] {
    const SenderStats stats = server.set.Close().at(0);
    EXPECT_EQ(stats.sent, 3);
    EXPECT_EQ(stats.dropped, 0);
    EXPECT_EQ(stats.clients, 1);
  });
  std::optional<std::string> end = client.ReadText(2000);
  ASSERT_TRUE(end);
  EXPECT_EQ(nlohmann::json::parse(*end).at("type"), "end");
  EXPECT_FALSE(client.ReadText(2000));  // The close frame.
  closer.join();
}

TEST(WebSocketSender, StalledClientLosesOldestPosesOthersGetAll) {
  Server server = OpenServer();
  // Each client reads its hello first: the server sends it once the client is registered, so
  // no pose can go out before a client is there to get it.
  WebSocketClient stalled(server.port, /*receive_buffer_bytes=*/2048);
  ASSERT_TRUE(stalled.upgraded());
  ASSERT_TRUE(stalled.ReadText(2000));  // Then never reads again.
  WebSocketClient reader(server.port);
  ASSERT_TRUE(reader.upgraded());
  ASSERT_TRUE(reader.ReadText(2000));
  constexpr int kPoses = 600;
  std::atomic<int> received{0};
  double last_time = -1.0;
  std::thread read([&] {
    while (auto text = reader.ReadText(3000)) {
      const nlohmann::json j = nlohmann::json::parse(*text);
      if (j.at("type") == "pose") {
        ++received;
        last_time = j.at("time_s").get<double>();
      }
      if (j.at("type") == "end") break;
    }
  });
  for (int i = 0; i < kPoses; ++i) {
    server.set.Send(YawPose(1.0, i * 0.01));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // The reading client keeps up (on a loaded machine its thread can be held back longer
    // than its queue of 32 poses lasts): wait, bounded, while it is 16 poses behind.
    for (int wait = 0; wait < 2000 && i + 1 - received.load() > 16; ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  const SenderStats stats = server.set.Close().at(0);
  read.join();
  EXPECT_EQ(stats.sent, kPoses);
  EXPECT_EQ(stats.clients, 2);
  EXPECT_GT(stats.dropped, 100);  // The stalled client's backlog beyond its queue.
  EXPECT_LE(stats.dropped, kPoses);
  EXPECT_EQ(received.load(), kPoses);
  EXPECT_NEAR(last_time, (kPoses - 1) * 0.01, 1e-9);
}

TEST(WebSocketSender, DisconnectingClientIsForgotten) {
  Server server = OpenServer();
  {
    WebSocketClient leaving(server.port);
    ASSERT_TRUE(leaving.upgraded());
    ASSERT_TRUE(leaving.ReadText(2000));
    server.set.Send(YawPose(1.0, 0.0));
    leaving.Disconnect();
  }
  for (int i = 0; i < 200; ++i) {
    server.set.Send(YawPose(1.0, i * 0.01));
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  WebSocketClient later(server.port);
  ASSERT_TRUE(later.upgraded());
  ASSERT_TRUE(later.ReadText(2000));  // hello
  server.set.Send(YawPose(5.0, 3.0));
  std::optional<std::string> text = later.ReadText(2000);
  ASSERT_TRUE(text);
  EXPECT_NEAR(nlohmann::json::parse(*text).at("yaw_deg").get<double>(), 5.0, 1e-9);
  const SenderStats stats = server.set.Close().at(0);
  EXPECT_EQ(stats.sent, 202);
  EXPECT_EQ(stats.clients, 2);
}

TEST(WebSocketSender, ServesTheAudio) {
  const std::string audio = (headmotion::testing::TempDir() / "speech.wav").string();
  const std::string bytes = "RIFF....WAVEfmt " + std::string(1000, 'x');
  headmotion::testing::WriteFile(audio, bytes);
  Server server = OpenServer(audio);
  WebSocketClient client(server.port);
  ASSERT_TRUE(client.upgraded());
  const nlohmann::json h = nlohmann::json::parse(client.ReadText(2000).value_or("{}"));
  EXPECT_EQ(h.at("audio"), "/audio");
  // A plain HTTP request on the same port.
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(server.port));
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  const std::string request = "GET /audio HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ASSERT_EQ(send(fd, request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
  std::string response;
  for (int i = 0; i < 200; ++i) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 2000) <= 0) break;
    char buffer[4096];
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<size_t>(n));
  }
  close(fd);
  EXPECT_EQ(response.rfind("HTTP/1.1 200", 0), 0u) << response.substr(0, 200);
  EXPECT_NE(response.find("Content-Type: audio/wav"), std::string::npos);
  EXPECT_NE(response.find("Access-Control-Allow-Origin: *"), std::string::npos);
  ASSERT_GE(response.size(), bytes.size());
  EXPECT_EQ(response.substr(response.size() - bytes.size()), bytes);
  server.set.Close();
}

TEST(WebSocketSender, PortInUseIsRefused) {
  Server first = OpenServer();
  Result<SenderSet> second =
      SenderSet::Open({"ws://127.0.0.1:" + std::to_string(first.port)}, SenderOptions{});
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().ToString().find("cannot listen"), std::string::npos)
      << second.error().ToString();
  first.set.Close();
}

}  // namespace
}  // namespace headmotion::live
