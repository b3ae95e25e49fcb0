// Loopback receivers and decoders for the live tests, written from the protocol descriptions
// (docs/live.md) independently of src/live: a UDP socket on 127.0.0.1, an OSC packet parser,
// opentrack and Live Link Face decoders, and a minimal WebSocket client.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace headmotion::testing {

// A UDP socket bound to 127.0.0.1 on a free port.
class UdpReceiver {
 public:
  UdpReceiver() {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    socklen_t n = sizeof(a);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
    port_ = ntohs(a.sin_port);
    int big = 4 << 20;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof(big));
  }
  ~UdpReceiver() { close(fd_); }
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  int port() const { return port_; }
  // The next datagram, waiting at most timeout_ms.
  std::optional<std::vector<uint8_t>> Receive(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    std::vector<uint8_t> buffer(65536);
    const ssize_t n = recv(fd_, buffer.data(), buffer.size(), 0);
    if (n < 0) return std::nullopt;
    buffer.resize(static_cast<size_t>(n));
    return buffer;
  }
  // Every datagram arriving until `quiet_ms` pass without one (at most `limit`).
  std::vector<std::vector<uint8_t>> ReceiveAll(int first_timeout_ms, int quiet_ms, size_t limit) {
    std::vector<std::vector<uint8_t>> all;
    int timeout = first_timeout_ms;
    while (all.size() < limit) {
      auto d = Receive(timeout);
      if (!d) break;
      all.push_back(std::move(*d));
      timeout = quiet_ms;
    }
    return all;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

inline uint32_t BigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
inline float BigEndianFloat(const uint8_t* p) {
  const uint32_t bits = BigEndian32(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// OSC 1.0: messages (address, type tags ",..." with i f s, 4-byte aligned) and bundles
// ("#bundle", 8-byte time tag, size-prefixed elements).
struct OscMessage {
  std::string address;
  std::vector<std::variant<int32_t, float, std::string>> args;
  float f(size_t i) const { return std::get<float>(args.at(i)); }
  const std::string& s(size_t i) const { return std::get<std::string>(args.at(i)); }
};

struct OscPacket {
  bool bundle = false;
  uint64_t time_tag = 0;
  std::vector<OscMessage> messages;
  const OscMessage* Find(const std::string& address) const {
    for (const auto& m : messages) {
      if (m.address == address) return &m;
    }
    return nullptr;
  }
};

namespace osc_detail {
inline bool ReadString(const uint8_t* data, size_t size, size_t& at, std::string& out) {
  const size_t start = at;
  while (at < size && data[at] != 0) ++at;
  if (at >= size) return false;
  out.assign(reinterpret_cast<const char*>(data + start), at - start);
  at = (at + 4) & ~size_t{3};  // The terminator, then padding to a multiple of four.
  return at <= size;
}
inline bool ParseMessage(const uint8_t* data, size_t size, OscMessage& m) {
  size_t at = 0;
  std::string tags;
  if (!ReadString(data, size, at, m.address) || !ReadString(data, size, at, tags)) return false;
  if (tags.empty() || tags[0] != ',') return false;
  for (size_t t = 1; t < tags.size(); ++t) {
    if (tags[t] == 'i' || tags[t] == 'f') {
      if (at + 4 > size) return false;
      if (tags[t] == 'i') {
        m.args.emplace_back(static_cast<int32_t>(BigEndian32(data + at)));
      } else {
        m.args.emplace_back(BigEndianFloat(data + at));
      }
      at += 4;
    } else if (tags[t] == 's') {
      std::string s;
      if (!ReadString(data, size, at, s)) return false;
      m.args.emplace_back(s);
    } else {
      return false;
    }
  }
  return at == size;
}
}  // namespace osc_detail

inline std::optional<OscPacket> ParseOsc(const std::vector<uint8_t>& bytes) {
  OscPacket packet;
  const uint8_t* data = bytes.data();
  const size_t size = bytes.size();
  if (size >= 16 && std::memcmp(data, "#bundle\0", 8) == 0) {
    packet.bundle = true;
    packet.time_tag = (uint64_t{BigEndian32(data + 8)} << 32) | BigEndian32(data + 12);
    size_t at = 16;
    while (at < size) {
      if (at + 4 > size) return std::nullopt;
      const uint32_t n = BigEndian32(data + at);
      at += 4;
      if (at + n > size || n % 4 != 0) return std::nullopt;
      OscMessage m;
      if (!osc_detail::ParseMessage(data + at, n, m)) return std::nullopt;
      packet.messages.push_back(std::move(m));
      at += n;
    }
    return packet;
  }
  OscMessage m;
  if (!osc_detail::ParseMessage(data, size, m)) return std::nullopt;
  packet.messages.push_back(std::move(m));
  return packet;
}

// opentrack: six little-endian doubles.
struct OpenTrackValues {
  double x, y, z, yaw, pitch, roll;
};
inline std::optional<OpenTrackValues> ParseOpenTrack(const std::vector<uint8_t>& bytes) {
  if (bytes.size() != 48) return std::nullopt;
  double v[6];
  for (int i = 0; i < 6; ++i) {
    uint64_t bits = 0;
    for (int b = 7; b >= 0; --b) bits = (bits << 8) | bytes[static_cast<size_t>(i * 8 + b)];
    std::memcpy(&v[i], &bits, 8);
  }
  return OpenTrackValues{v[0], v[1], v[2], v[3], v[4], v[5]};
}

// Live Link Face, version 6, big-endian.
struct LiveLinkFrame {
  int version = 0;
  std::string device, subject;
  int32_t frame = 0;
  float sub_frame = 0;
  int32_t rate_numerator = 0, rate_denominator = 0;
  std::vector<float> values;
};
inline std::optional<LiveLinkFrame> ParseLiveLink(const std::vector<uint8_t>& b) {
  LiveLinkFrame f;
  size_t at = 0;
  auto need = [&](size_t n) { return at + n <= b.size(); };
  if (!need(1)) return std::nullopt;
  f.version = b[at++];
  for (std::string* s : {&f.device, &f.subject}) {
    if (!need(4)) return std::nullopt;
    const uint32_t n = BigEndian32(&b[at]);
    at += 4;
    if (!need(n)) return std::nullopt;
    s->assign(reinterpret_cast<const char*>(&b[at]), n);
    at += n;
  }
  if (!need(17)) return std::nullopt;
  f.frame = static_cast<int32_t>(BigEndian32(&b[at]));
  f.sub_frame = BigEndianFloat(&b[at + 4]);
  f.rate_numerator = static_cast<int32_t>(BigEndian32(&b[at + 8]));
  f.rate_denominator = static_cast<int32_t>(BigEndian32(&b[at + 12]));
  const int count = b[at + 16];
  at += 17;
  if (b.size() != at + 4 * static_cast<size_t>(count)) return std::nullopt;
  for (int i = 0; i < count; ++i) f.values.push_back(BigEndianFloat(&b[at + 4 * static_cast<size_t>(i)]));
  return f;
}

// A WebSocket client over a plain TCP socket (RFC 6455): the opening handshake, then text
// frames from the server, which are never masked.
class WebSocketClient {
 public:
  // Connects to 127.0.0.1:port; a small receive buffer makes a client that stops reading
  // stall its server quickly.
  explicit WebSocketClient(int port, int receive_buffer_bytes = 0) {
    fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (receive_buffer_bytes > 0) {
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof(receive_buffer_bytes));
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<uint16_t>(port));
    if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) return;
    const std::string request =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
        "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    if (send(fd_, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) return;
    std::string head;
    while (head.find("\r\n\r\n") == std::string::npos && head.size() < 8192) {
      char c;
      if (!ReadExact(&c, 1, 3000)) return;
      head += c;
    }
    // The accept key RFC 6455 gives for this request key.
    upgraded_ = head.rfind("HTTP/1.1 101", 0) == 0 &&
                head.find("s3pPLMBiTxaQ9kYGzzhZRbK+xOo=") != std::string::npos;
  }
  ~WebSocketClient() { Disconnect(); }
  WebSocketClient(const WebSocketClient&) = delete;
  WebSocketClient& operator=(const WebSocketClient&) = delete;
  bool upgraded() const { return upgraded_; }
  void Disconnect() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }
  // The next text message (nullopt at a close frame, an error or after timeout_ms).
  std::optional<std::string> ReadText(int timeout_ms) {
    while (true) {
      uint8_t h[2];
      if (!ReadExact(h, 2, timeout_ms)) return std::nullopt;
      const int opcode = h[0] & 0x0f;
      uint64_t length = h[1] & 0x7f;
      if (h[1] & 0x80) return std::nullopt;  // A server never masks.
      if (length == 126 || length == 127) {
        uint8_t ext[8];
        const size_t n = length == 126 ? 2 : 8;
        if (!ReadExact(ext, n, timeout_ms)) return std::nullopt;
        length = 0;
        for (size_t i = 0; i < n; ++i) length = (length << 8) | ext[i];
      }
      std::string payload(length, '\0');
      if (length && !ReadExact(payload.data(), length, timeout_ms)) return std::nullopt;
      if (opcode == 0x1) return payload;
      if (opcode == 0x8) return std::nullopt;
    }
  }

 private:
  bool ReadExact(void* out, size_t n, int timeout_ms) {
    auto* p = static_cast<char*>(out);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (n > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0 || fd_ < 0) return false;
      pollfd pf{fd_, POLLIN, 0};
      if (poll(&pf, 1, static_cast<int>(left)) <= 0) return false;
      const ssize_t got = recv(fd_, p, n, 0);
      if (got <= 0) return false;
      p += got;
      n -= static_cast<size_t>(got);
    }
    return true;
  }
  int fd_ = -1;
  bool upgraded_ = false;
};

// A free TCP port on 127.0.0.1 (bound, read, released).
inline int FreeTcpPort() {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t n = sizeof(a);
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return ntohs(a.sin_port);
}

}  // namespace headmotion::testing
