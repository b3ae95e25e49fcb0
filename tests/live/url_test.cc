#include <gtest/gtest.h>

#include "headmotion/live/sender.h"

namespace headmotion::live {
namespace {

TEST(SenderUrl, DefaultPortsPerScheme) {
  const std::pair<const char*, int> cases[] = {{"vmc://127.0.0.1", 39539},
                                               {"osc://127.0.0.1", 9000},
                                               {"opentrack://127.0.0.1", 4242},
                                               {"livelink://127.0.0.1", 11111}};
  for (const auto& [text, port] : cases) {
    Result<SenderUrl> url = ParseSenderUrl(text);
    ASSERT_TRUE(url) << text << ": " << url.error().ToString();
    EXPECT_EQ(url->host, "127.0.0.1");
    EXPECT_EQ(url->port, port) << text;
  }
}

TEST(SenderUrl, HostPortQueryAndIpv6) {
  Result<SenderUrl> url = ParseSenderUrl("livelink://192.168.1.20:11112?subject=Ada%20L&fps=30");
  ASSERT_TRUE(url);
  EXPECT_EQ(url->scheme, Scheme::kLiveLink);
  EXPECT_EQ(url->host, "192.168.1.20");
  EXPECT_EQ(url->port, 11112);
  EXPECT_EQ(url->query.at("subject"), "Ada L");
  EXPECT_EQ(url->query.at("fps"), "30");
  Result<SenderUrl> v6 = ParseSenderUrl("ws://[::1]:8765");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 8765);
  Result<SenderUrl> local = ParseSenderUrl("ws://:8765");  // No host: loopback only.
  ASSERT_TRUE(local);
  EXPECT_EQ(local->host, "127.0.0.1");
  Result<SenderUrl> any = ParseSenderUrl("ws://127.0.0.1:0");
  ASSERT_TRUE(any);
  EXPECT_EQ(any->port, 0);
}

TEST(SenderUrl, Jsonl) {
  Result<SenderUrl> out = ParseSenderUrl("jsonl:-");
  ASSERT_TRUE(out);
  EXPECT_EQ(out->scheme, Scheme::kJsonl);
  EXPECT_EQ(out->path, "-");
  Result<SenderUrl> file = ParseSenderUrl("jsonl:poses.jsonl");
  ASSERT_TRUE(file);
  EXPECT_EQ(file->path, "poses.jsonl");
}

// One malformed URL per case; each names the URL and the reason.
TEST(SenderUrl, RefusesMalformed) {
  const std::pair<const char*, const char*> cases[] = {
      {"127.0.0.1:39539", "not a URL"},
      {"vrm://127.0.0.1:1", "unknown scheme 'vrm'"},
      {"vmc://", "no host"},
      {"vmc://:39539", "no host"},
      {"vmc://127.0.0.1:", "empty port"},
      {"vmc://127.0.0.1:0", "out of range"},
      {"vmc://127.0.0.1:65536", "out of range"},
      {"opentrack://127.0.0.1:-1", "out of range"},
      {"opentrack://127.0.0.1:42x", "not a number"},
      {"ws://127.0.0.1", "name the port"},
      {"ws://127.0.0.1:8765/path", "path"},
      {"vmc://127.0.0.1?subject=x", "unknown option 'subject'"},
      {"livelink://127.0.0.1?subject=a&subject=b", "given twice"},
      {"livelink://127.0.0.1?subject=%4", "percent"},
      {"ws://[::1:8765", "unclosed"},
      {"jsonl:", "after 'jsonl:'"},
  };
  for (const auto& [text, reason] : cases) {
    Result<SenderUrl> url = ParseSenderUrl(text);
    ASSERT_FALSE(url) << text;
    EXPECT_EQ(url.error().code, ErrorCode::kInvalidArgument) << text;
    const std::string message = url.error().ToString();
    EXPECT_NE(message.find(text), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

// (An unresolvable host is refused too, but resolving one may wait for a DNS server.)
TEST(SenderSet, OpenFailsOnBadOptions) {
  SenderOptions options;
  Result<SenderSet> fps = SenderSet::Open({"livelink://127.0.0.1?fps=0"}, options);
  ASSERT_FALSE(fps);
  EXPECT_NE(fps.error().ToString().find("fps"), std::string::npos);
  Result<SenderSet> osc = SenderSet::Open({"osc://127.0.0.1?rotation=no-slash"}, options);
  ASSERT_FALSE(osc);
  EXPECT_NE(osc.error().ToString().find("must start with '/'"), std::string::npos);
}

}  // namespace
}  // namespace headmotion::live
