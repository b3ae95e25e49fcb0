// The WebSocket server behind ws:// senders: a thread running asio, one bounded queue per
// client. Kept free of websocketpp types because websocketpp builds as C++17 only (see
// CMakeLists.txt); this header is included from both standards.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace headmotion::live::internal {

struct WebSocketServerOptions {
  std::string host = "127.0.0.1";  // Bind address (resolved; the first address is used).
  int port = 0;                    // 0: any free port.
  std::string audio_path;          // Served at GET /audio when not empty.
  std::string hello;               // First message to every client (JSON text).
  size_t queue = 32;               // Messages a client may fall behind before the oldest go.
  size_t socket_buffer_bytes = 16384;  // Kernel send buffer per client: keeps a stalled
                                       // client's backlog small, so drops show up quickly.
};

struct WebSocketServerStats {
  int64_t dropped = 0;  // Messages dropped across clients (oldest first).
  int64_t clients = 0;  // Clients that connected.
};

class WebSocketServer {
 public:
  // Binds and starts serving; nullptr with `error` set when the address cannot be used
  // (port in use, unknown host).
  static std::unique_ptr<WebSocketServer> Start(const WebSocketServerOptions& options,
                                                std::string* error);
  virtual ~WebSocketServer() = default;
  virtual int port() const = 0;
  // Queues `message` for every connected client; returns at once.
  virtual void Broadcast(std::string message) = 0;
  // Sends `last` to every client, closes the connections (waiting at most `grace_ms` for their
  // close handshakes), stops the thread. Idempotent.
  virtual WebSocketServerStats Stop(const std::string& last, int grace_ms) = 0;
};

}  // namespace headmotion::live::internal
