// A non-blocking UDP socket that sends datagrams to one destination; nothing is ever waited for.
#pragma once

#include <sys/socket.h>

#include <string>

#include "headmotion/core/result.h"

namespace headmotion::live::internal {

class UdpSocket {
 public:
  // Resolves host (a name or a numeric IPv4 / IPv6 address) and opens the socket.
  static Result<UdpSocket> Open(const std::string& host, int port, const std::string& label);
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  // True when the datagram left. No receiver (ICMP port unreachable) is not an error: UDP
  // receivers come and go. A full buffer returns false, as does a real error (in `error`).
  bool Send(const char* data, size_t size, std::string* error);
  void Close();

 private:
  UdpSocket() = default;
  int fd_ = -1;
  sockaddr_storage address_{};
  socklen_t address_size_ = 0;
};

}  // namespace headmotion::live::internal
