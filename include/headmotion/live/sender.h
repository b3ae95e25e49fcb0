// headmotion live: pose senders, one per URL, for the apps that draw the character.
//
//   live::SenderOptions options;                       // stdout, audio to serve, queue sizes
//   Result<live::SenderSet> set = live::SenderSet::Open({"vmc://127.0.0.1:39539",
//                                                        "ws://127.0.0.1:8765"}, options);
//   for (...) set->Send(pose);                         // never blocks on a receiver
//   for (const live::SenderStats& s : set->Close()) Print(s);   // counts and drops
//
// Schemes (docs/live.md gives every packet and axis mapping):
//   jsonl:-  jsonl:FILE        JSON lines (one object per pose)
//   vmc://HOST[:PORT]          VMC protocol, OSC over UDP (default port 39539)
//   osc://HOST[:PORT][?position=ADDR&rotation=ADDR&quaternion=ADDR]
//                              generic OSC (default VRChat's head tracker addresses, port 9000)
//   opentrack://HOST[:PORT]    opentrack "UDP over network" input (default port 4242)
//   livelink://HOST[:PORT][?subject=NAME&device=ID&fps=N]
//                              Unreal Live Link Face packets (default port 11111)
//   ws://[HOST]:PORT           a WebSocket server on HOST (none: 127.0.0.1; port 0: any free
//                              port), sending each pose as JSON, serving the audio at /audio
// Servers bind exactly the host given (127.0.0.1 for a local viewer); UDP senders send to it.
// Opening checks everything that can be checked before playing: syntax, scheme, port range,
// that the host resolves and that a server's port is free.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/live/pose.h"

namespace headmotion::live {

enum class Scheme { kJsonl, kVmc, kOsc, kOpenTrack, kLiveLink, kWebSocket };

// "jsonl", "vmc", "osc", "opentrack", "livelink", "ws".
const char* SchemeName(Scheme scheme);

struct SenderUrl {
  std::string text;  // As given.
  Scheme scheme = Scheme::kJsonl;
  std::string host;  // UDP destination or server bind address; empty for jsonl.
  int port = 0;      // 1..65535 (ws: 0..65535, 0 picks a free port); 0 for jsonl.
  std::string path;  // jsonl: "-" or a file path.
  std::map<std::string, std::string> query;  // ?key=value&... (percent-decoded)
};

// Parses and checks a URL: unknown schemes, a missing host, ports out of range, unknown or
// repeated query keys are refused with the URL named.
Result<SenderUrl> ParseSenderUrl(const std::string& url);

struct SenderStats {
  std::string url;
  int64_t sent = 0;     // Poses handed to the transport (UDP datagrams, lines, WebSocket
                        // messages counted per pose, once for all clients).
  int64_t dropped = 0;  // Poses not delivered: a full socket buffer, a stalled client's queue
                        // overflowing (oldest first), a write error after which the sender stops.
  int64_t clients = 0;  // WebSocket: clients that connected over the sender's life.
  std::string error;    // The first transport error met, empty when none.
};

struct SenderOptions {
  std::ostream* out = nullptr;  // jsonl:- writes here (nullptr: std::cout).
  std::string audio_path;       // Served by ws:// at /audio when not empty.
  double speed = 1.0;           // Told to WebSocket clients (audio playback rate).
  size_t websocket_queue = 32;  // Poses a WebSocket client may fall behind before the oldest go.
  // Called once with the address a server listens on ("ws://127.0.0.1:40123"), e.g. to print
  // it when port 0 was asked for.
  std::function<void(const std::string&)> on_listening;
};

class PoseSender {
 public:
  virtual ~PoseSender() = default;
  // Sends one pose; never blocks on a slow or absent receiver (such poses are dropped).
  virtual void Send(const Pose& pose) = 0;
  // Flushes, closes and reports; idempotent (a second call returns the same figures).
  virtual SenderStats Close() = 0;
};

Result<std::unique_ptr<PoseSender>> OpenSender(const SenderUrl& url, const SenderOptions& options);

// Several senders fed the same poses.
class SenderSet {
 public:
  // Parses every URL first, then opens them in order; on any failure those opened are closed.
  static Result<SenderSet> Open(const std::vector<std::string>& urls, const SenderOptions& options);
  // Checks the URLs only (for a command that wants to fail before any work).
  static Status Check(const std::vector<std::string>& urls);

  void Send(const Pose& pose);
  std::vector<SenderStats> Close();
  size_t size() const { return senders_.size(); }

 private:
  std::vector<std::unique_ptr<PoseSender>> senders_;
};

}  // namespace headmotion::live
