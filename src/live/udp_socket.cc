#include "udp_socket.h"

#include <netdb.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace headmotion::live::internal {

Result<UdpSocket> UdpSocket::Open(const std::string& host, int port, const std::string& label) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int resolved = getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
  if (resolved != 0) {
    return MakeError(ErrorCode::kInvalidArgument, "", "",
                     "--send " + label + ": cannot resolve host '" + host +
                         "': " + gai_strerror(resolved));
  }
  UdpSocket socket;
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                            a->ai_protocol);
    if (fd < 0) continue;
    socket.fd_ = fd;
    std::memcpy(&socket.address_, a->ai_addr, a->ai_addrlen);
    socket.address_size_ = a->ai_addrlen;
    break;
  }
  freeaddrinfo(found);
  if (socket.fd_ < 0) {
    return MakeError(ErrorCode::kIo, "", "",
                     "--send " + label + ": cannot open a UDP socket: " + std::strerror(errno));
  }
  return socket;
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept { *this = std::move(other); }

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = std::exchange(other.fd_, -1);
    address_ = other.address_;
    address_size_ = other.address_size_;
  }
  return *this;
}

UdpSocket::~UdpSocket() { Close(); }

void UdpSocket::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpSocket::Send(const char* data, size_t size, std::string* error) {
  if (fd_ < 0) return false;
  const ssize_t sent = ::sendto(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL,
                                reinterpret_cast<const sockaddr*>(&address_), address_size_);
  if (sent == static_cast<ssize_t>(size)) return true;
  if (sent < 0 && (errno == ECONNREFUSED || errno == EHOSTUNREACH || errno == ENETUNREACH)) {
    return true;  // Nobody listening right now: the datagram is gone, as UDP promises.
  }
  if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return false;
  if (error && error->empty()) error->assign(sent < 0 ? std::strerror(errno) : "short write");
  return false;
}

}  // namespace headmotion::live::internal
