#include "app/udp.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace ph::net {

std::string Address::text() const {
  char host[INET_ADDRSTRLEN] = "";
  inet_ntop(AF_INET, &sa.sin_addr, host, sizeof host);
  return std::string(host) + ":" + std::to_string(ntohs(sa.sin_port));
}

std::optional<Address> parse_address(const std::string& s, std::string& why) {
  const std::size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) {
    why = "must be HOST:PORT (e.g. 127.0.0.1:5005), got '" + s + "'";
    return std::nullopt;
  }
  std::string host = s.substr(0, colon);
  const std::string port = s.substr(colon + 1);
  if (host == "localhost") host = "127.0.0.1";
  const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  const long p = digits ? std::strtol(port.c_str(), nullptr, 10) : -1;
  if (!digits || p > 65535) {
    why = "the port must be an integer from 0 to 65535, got '" + port + "'";
    return std::nullopt;
  }
  Address a;
  a.sa.sin_family = AF_INET;
  a.sa.sin_port = htons(static_cast<unsigned short>(p));
  if (inet_pton(AF_INET, host.c_str(), &a.sa.sin_addr) != 1) {
    why = "the host must be a dotted IPv4 address or localhost, got '" + host + "'";
    return std::nullopt;
  }
  return a;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) close(fd_);
}

bool UdpSocket::open(const Address& local, std::string& why) {
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    why = std::string("cannot open a UDP socket: ") + std::strerror(errno);
    return false;
  }
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&local.sa), sizeof local.sa) != 0) {
    why = "cannot bind " + local.text() + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

Address UdpSocket::local() const {
  Address a;
  socklen_t n = sizeof a.sa;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a.sa), &n);
  return a;
}

bool UdpSocket::send(const Address& to, const std::string& bytes) {
  return sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to.sa), sizeof to.sa) == static_cast<ssize_t>(bytes.size());
}

bool UdpSocket::receive(std::string& bytes, Address& from, double timeout_s, std::size_t max, std::size_t* size) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1e3));
  if (poll(&p, 1, ms) <= 0 || !(p.revents & POLLIN)) return false;
  bytes.resize(max);
  socklen_t n = sizeof from.sa;
  const ssize_t got = recvfrom(fd_, bytes.data(), bytes.size(), MSG_TRUNC, reinterpret_cast<sockaddr*>(&from.sa), &n);
  if (got < 0) return false;
  bytes.resize(std::min<std::size_t>(static_cast<std::size_t>(got), max));  // longer than max: cut, still refused as oversized
  if (size) *size = static_cast<std::size_t>(got);
  return true;
}

}  // namespace ph::net
