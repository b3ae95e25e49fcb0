#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>

#include "headmotion/core/text.h"
#include "headmotion/live/encode.h"
#include "headmotion/live/sender.h"
#include "udp_socket.h"
#include "websocket_server.h"

namespace headmotion::live {
namespace {

// Keeps every OSC packet within encode.cc's buffer.
constexpr size_t kMaxOscAddress = 256;

Error SendError(const SenderUrl& url, ErrorCode code, const std::string& message) {
  return MakeError(code, "", "", "--send " + url.text + ": " + message);
}

// jsonl:- and jsonl:FILE. A file is written as poses come (a live log, not an atomic output).
class JsonlSender final : public PoseSender {
 public:
  JsonlSender(std::string url, std::ostream* out, std::unique_ptr<std::ofstream> file)
      : out_(out), file_(std::move(file)) {
    stats_.url = std::move(url);
  }
  void Send(const Pose& pose) override {
    if (closed_ || failed_) {
      ++stats_.dropped;
      return;
    }
    *out_ << PoseJson(pose) << '\n';
    out_->flush();  // A reader on a pipe sees each pose when it is due.
    if (!*out_) {
      failed_ = true;
      stats_.error = "write failed";
      ++stats_.dropped;
      return;
    }
    ++stats_.sent;
  }
  SenderStats Close() override {
    if (!closed_) {
      closed_ = true;
      if (file_) {
        file_->close();
        if (!*file_ && stats_.error.empty()) stats_.error = "write failed";
      }
    }
    return stats_;
  }

 private:
  std::ostream* out_;
  std::unique_ptr<std::ofstream> file_;
  SenderStats stats_;
  bool closed_ = false, failed_ = false;
};

// Every UDP protocol: a pose becomes one or more datagrams.
using DatagramEncoder = std::function<std::vector<std::vector<char>>(const Pose&)>;

class UdpSender final : public PoseSender {
 public:
  UdpSender(std::string url, internal::UdpSocket socket, DatagramEncoder encode)
      : socket_(std::move(socket)), encode_(std::move(encode)) {
    stats_.url = std::move(url);
  }
  void Send(const Pose& pose) override {
    if (closed_) {
      ++stats_.dropped;
      return;
    }
    bool all = true;
    for (const std::vector<char>& datagram : encode_(pose)) {
      all = socket_.Send(datagram.data(), datagram.size(), &stats_.error) && all;
    }
    ++(all ? stats_.sent : stats_.dropped);
  }
  SenderStats Close() override {
    closed_ = true;
    socket_.Close();
    return stats_;
  }

 private:
  internal::UdpSocket socket_;
  DatagramEncoder encode_;
  SenderStats stats_;
  bool closed_ = false;
};

class WebSocketSender final : public PoseSender {
 public:
  WebSocketSender(std::string url, std::unique_ptr<internal::WebSocketServer> server)
      : server_(std::move(server)) {
    stats_.url = std::move(url);
  }
  ~WebSocketSender() override { Close(); }
  void Send(const Pose& pose) override {
    if (closed_) {
      ++stats_.dropped;
      return;
    }
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const double unix_ms = std::chrono::duration<double, std::milli>(now).count();
    // PoseJson's object with the message type and the wall-clock send time in front, from
    // which a client on the same machine measures its delay.
    std::string message = "{\"type\":\"pose\",\"sent_unix_ms\":" + FormatDouble(unix_ms, 16) +
                          "," + PoseJson(pose).substr(1);
    server_->Broadcast(std::move(message));
    ++stats_.sent;
  }
  SenderStats Close() override {
    if (!closed_) {
      closed_ = true;
      const internal::WebSocketServerStats s = server_->Stop("{\"type\":\"end\"}", 300);
      stats_.dropped += s.dropped;
      stats_.clients = s.clients;
    }
    return stats_;
  }

 private:
  std::unique_ptr<internal::WebSocketServer> server_;
  SenderStats stats_;
  bool closed_ = false;
};

Result<internal::UdpSocket> OpenUdp(const SenderUrl& url) {
  return internal::UdpSocket::Open(url.host, url.port, url.text);
}

std::string QueryOr(const SenderUrl& url, const std::string& key, const std::string& fallback) {
  auto it = url.query.find(key);
  return it == url.query.end() ? fallback : it->second;
}

Result<std::unique_ptr<PoseSender>> OpenJsonl(const SenderUrl& url, const SenderOptions& options) {
  if (url.path == "-") {
    return std::unique_ptr<PoseSender>(
        new JsonlSender(url.text, options.out ? options.out : &std::cout, nullptr));
  }
  auto file = std::make_unique<std::ofstream>(url.path, std::ios::binary | std::ios::trunc);
  if (!*file) {
    return MakeError(ErrorCode::kIo, url.path, "",
                     std::string("cannot open for writing: ") + std::strerror(errno));
  }
  std::ostream* out = file.get();
  return std::unique_ptr<PoseSender>(new JsonlSender(url.text, out, std::move(file)));
}

Result<std::unique_ptr<PoseSender>> OpenWebSocket(const SenderUrl& url,
                                                  const SenderOptions& options) {
  internal::WebSocketServerOptions ws;
  ws.host = url.host;
  ws.port = url.port;
  ws.audio_path = options.audio_path;
  ws.queue = options.websocket_queue;
  ws.hello = "{\"type\":\"hello\",\"audio\":" +
             std::string(options.audio_path.empty() ? "null" : "\"/audio\"") +
             ",\"speed\":" + FormatDouble(options.speed) + "}";
  std::string error;
  std::unique_ptr<internal::WebSocketServer> server = internal::WebSocketServer::Start(ws, &error);
  if (!server) return SendError(url, ErrorCode::kIo, error);
  const std::string host = url.host.find(':') != std::string::npos ? "[" + url.host + "]" : url.host;
  if (options.on_listening) options.on_listening("ws://" + host + ":" + std::to_string(server->port()));
  return std::unique_ptr<PoseSender>(new WebSocketSender(url.text, std::move(server)));
}

}  // namespace

Result<std::unique_ptr<PoseSender>> OpenSender(const SenderUrl& url,
                                               const SenderOptions& options) {
  switch (url.scheme) {
    case Scheme::kJsonl:
      return OpenJsonl(url, options);
    case Scheme::kWebSocket:
      return OpenWebSocket(url, options);
    default:
      break;
  }
  DatagramEncoder encode;
  if (url.scheme == Scheme::kVmc) {
    encode = [](const Pose& p) { return std::vector<std::vector<char>>{EncodeVmc(p)}; };
  } else if (url.scheme == Scheme::kOpenTrack) {
    encode = [](const Pose& p) { return std::vector<std::vector<char>>{EncodeOpenTrack(p)}; };
  } else if (url.scheme == Scheme::kOsc) {
    OscAddresses addresses;
    addresses.position = QueryOr(url, "position", addresses.position);
    addresses.rotation = QueryOr(url, "rotation", addresses.rotation);
    addresses.quaternion = QueryOr(url, "quaternion", addresses.quaternion);
    for (const std::string* a : {&addresses.position, &addresses.rotation, &addresses.quaternion}) {
      if (!a->empty() && ((*a)[0] != '/' || a->size() > kMaxOscAddress ||
                          a->find_first_of(" #*,?[]{}") != std::string::npos)) {
        return SendError(url, ErrorCode::kInvalidArgument,
                         "OSC address '" + *a + "' must start with '/', hold at most " +
                             std::to_string(kMaxOscAddress) +
                             " bytes and no space or # * , ? [ ] { }");
      }
    }
    if (addresses.position.empty() && addresses.rotation.empty() && addresses.quaternion.empty()) {
      return SendError(url, ErrorCode::kInvalidArgument, "every OSC address is off");
    }
    encode = [addresses](const Pose& p) { return EncodeOsc(p, addresses); };
  } else if (url.scheme == Scheme::kLiveLink) {
    LiveLinkOptions live_link;
    live_link.subject = QueryOr(url, "subject", live_link.subject);
    live_link.device = QueryOr(url, "device", live_link.device);
    const std::optional<long long> fps = ParseInt(QueryOr(url, "fps", "60"));
    if (!fps || *fps < 1 || *fps > 1000) {
      return SendError(url, ErrorCode::kInvalidArgument, "fps must be an integer in 1..1000");
    }
    if (live_link.subject.empty() || live_link.subject.size() > 255 || live_link.device.size() > 255) {
      return SendError(url, ErrorCode::kInvalidArgument,
                       "the subject must be 1..255 bytes and the device at most 255");
    }
    live_link.fps = static_cast<int>(*fps);
    encode = [live_link](const Pose& p) {
      return std::vector<std::vector<char>>{EncodeLiveLink(p, live_link)};
    };
  }
  Result<internal::UdpSocket> socket = OpenUdp(url);
  if (!socket) return socket.error();
  return std::unique_ptr<PoseSender>(new UdpSender(url.text, std::move(*socket), std::move(encode)));
}

}  // namespace headmotion::live
