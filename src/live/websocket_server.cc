#include "websocket_server.h"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <cctype>
#include <chrono>
#include <deque>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

namespace headmotion::live::internal {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

// The audio is read once, when first asked for, and held; recordings are minutes long.
constexpr std::streamoff kMaxAudioBytes = std::streamoff(1) << 30;

std::string AudioType(const std::string& path) {
  const size_t dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "wav") return "audio/wav";
  if (ext == "mp3") return "audio/mpeg";
  if (ext == "ogg" || ext == "opus") return "audio/ogg";
  if (ext == "flac") return "audio/flac";
  return "application/octet-stream";
}

class AsioWebSocketServer final : public WebSocketServer {
 public:
  explicit AsioWebSocketServer(const WebSocketServerOptions& options) : options_(options) {}

  ~AsioWebSocketServer() override { Stop("", 0); }

  bool Listen(std::string* error) {
    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    websocketpp::lib::error_code ec;
    server_.init_asio(ec);
    if (ec) return Fail(error, ec.message());
    server_.set_reuse_addr(true);  // Still refuses a port another socket listens on.
    // After the accept (an init handler would run on the socket before it is open).
    server_.set_tcp_post_init_handler([this](Handle h) {
      websocketpp::lib::error_code lookup;
      Server::connection_ptr con = server_.get_con_from_hdl(h, lookup);
      if (lookup || !con) return;
      asio::error_code ignored;
      con->get_socket().set_option(
          asio::socket_base::send_buffer_size(static_cast<int>(options_.socket_buffer_bytes)),
          ignored);
      con->get_socket().set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    server_.set_open_handler([this](Handle h) { OnOpen(h); });
    server_.set_close_handler([this](Handle h) { Forget(h); });
    server_.set_fail_handler([this](Handle h) { Forget(h); });
    server_.set_http_handler([this](Handle h) { OnHttp(h); });
    asio::ip::tcp::resolver resolver(server_.get_io_service());
    asio::error_code resolve_error;
    auto endpoints = resolver.resolve(options_.host, std::to_string(options_.port),
                                      asio::ip::resolver_base::passive, resolve_error);
    if (resolve_error || endpoints.empty()) {
      return Fail(error, "cannot resolve host '" + options_.host + "': " + resolve_error.message());
    }
    server_.listen(endpoints.begin()->endpoint(), ec);
    if (ec) return Fail(error, "cannot listen on " + options_.host + ":" +
                                   std::to_string(options_.port) + ": " + ec.message());
    asio::error_code local_error;
    const auto local = server_.get_local_endpoint(local_error);
    port_ = local_error ? options_.port : local.port();
    server_.start_accept(ec);
    if (ec) return Fail(error, ec.message());
    thread_ = std::thread([this] { server_.run(); });
    return true;
  }

  int port() const override { return port_; }

  void Broadcast(std::string message) override {
    if (stopped_) return;
    asio::post(server_.get_io_service(), [this, m = std::move(message)] {
      for (auto& [handle, queue] : clients_) {
        queue.push_back(m);
        if (queue.size() > options_.queue) {
          queue.pop_front();
          ++dropped_;
        }
        Flush(handle, queue);
      }
    });
  }

  WebSocketServerStats Stop(const std::string& last, int grace_ms) override {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    if (!stopped_.exchange(true) && thread_.joinable()) {
      asio::post(server_.get_io_service(), [this, last] {
        websocketpp::lib::error_code ec;
        server_.stop_listening(ec);
        // Handles first: a close may call the close handler, which edits clients_.
        std::vector<Handle> handles;
        for (auto& [handle, queue] : clients_) {
          if (!last.empty()) queue.push_back(last);
          // Everything still queued (at most the queue's bound) goes to websocketpp now, ahead
          // of the close frame, so that a client that keeps up gets every pose and the end.
          Flush(handle, queue, /*all=*/true);
          handles.push_back(handle);
        }
        for (const Handle& handle : handles) {
          server_.close(handle, websocketpp::close::status::going_away, "end of stream", ec);
        }
      });
      // Closing clients answer within the grace period; a stalled one never does.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(grace_ms);
      while (std::chrono::steady_clock::now() < deadline && open_count_ > 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      server_.stop();
      thread_.join();
    }
    return {dropped_, total_clients_};
  }

 private:
  using Queue = std::deque<std::string>;

  static bool Fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
  }

  void Forget(Handle h) {
    if (clients_.erase(h) > 0) --open_count_;
  }

  void OnOpen(Handle h) {
    ++total_clients_;
    ++open_count_;
    Queue& queue = clients_[h];
    if (!options_.hello.empty()) queue.push_back(options_.hello);
    Flush(h, queue);
  }

  // Hands the queue to websocketpp only while the client's previous messages have left its
  // buffer: a stalled client keeps its backlog here, bounded, instead of in websocketpp's
  // unbounded send queue. A timer retries while messages wait.
  void Flush(Handle h, Queue& queue, bool all = false) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr con = server_.get_con_from_hdl(h, ec);
    if (ec || !con) return;
    while (!queue.empty() && (all || con->get_buffered_amount() == 0)) {
      ec = con->send(queue.front(), websocketpp::frame::opcode::text);
      queue.pop_front();
      if (ec) break;
    }
    if (!queue.empty()) ArmRetry();
  }

  void ArmRetry() {
    if (retry_armed_) return;
    retry_armed_ = true;
    server_.set_timer(5, [this](const websocketpp::lib::error_code&) {
      retry_armed_ = false;
      for (auto& [handle, queue] : clients_) Flush(handle, queue);
    });
  }

  void OnHttp(Handle h) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr con = server_.get_con_from_hdl(h, ec);
    if (ec || !con) return;
    con->append_header("Access-Control-Allow-Origin", "*");
    con->append_header("Cache-Control", "no-store");
    if (con->get_resource() == "/audio" && !options_.audio_path.empty()) {
      if (!audio_loaded_) LoadAudio();
      if (!audio_.empty()) {
        con->append_header("Content-Type", AudioType(options_.audio_path));
        con->set_body(audio_);
        con->set_status(websocketpp::http::status_code::ok);
        return;
      }
    }
    con->set_body("not found\n");
    con->set_status(websocketpp::http::status_code::not_found);
  }

  void LoadAudio() {
    audio_loaded_ = true;
    std::ifstream in(options_.audio_path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (!in || size <= 0 || size > kMaxAudioBytes) return;
    in.seekg(0);
    audio_.assign(static_cast<size_t>(size), '\0');
    in.read(audio_.data(), size);
    if (!in) audio_.clear();
  }

  WebSocketServerOptions options_;
  Server server_;
  std::thread thread_;
  int port_ = 0;
  // Touched only on the asio thread:
  std::map<Handle, Queue, std::owner_less<Handle>> clients_;
  bool retry_armed_ = false;
  bool audio_loaded_ = false;
  std::string audio_;
  // Read by Stop from the calling thread:
  std::atomic<int64_t> dropped_{0};
  std::atomic<int64_t> total_clients_{0};
  std::atomic<int64_t> open_count_{0};
  std::atomic<bool> stopped_{false};
  std::mutex stop_mutex_;
};

}  // namespace

std::unique_ptr<WebSocketServer> WebSocketServer::Start(const WebSocketServerOptions& options,
                                                        std::string* error) {
  auto server = std::make_unique<AsioWebSocketServer>(options);
  if (!server->Listen(error)) return nullptr;
  return server;
}

}  // namespace headmotion::live::internal
