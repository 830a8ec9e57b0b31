#pragma once
// UDP on IPv4 for the bridge and the rig simulator: numeric HOST:PORT addresses, non-blocking
// datagrams, a poll with a timeout. The transport only; the protocol and safety are core/.
#include <netinet/in.h>

#include <optional>
#include <string>

namespace ph::net {

struct Address {
  sockaddr_in sa{};
  std::string text() const;  // "127.0.0.1:5000"
  bool operator==(const Address& o) const { return sa.sin_addr.s_addr == o.sa.sin_addr.s_addr && sa.sin_port == o.sa.sin_port; }
};
// "HOST:PORT" with a dotted IPv4 host (or "localhost") and a port 0..65535; the reason when not.
std::optional<Address> parse_address(const std::string& s, std::string& why);

class UdpSocket {
 public:
  UdpSocket() = default;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();
  // Binds to `local` (port 0: any free port). False with the reason.
  bool open(const Address& local, std::string& why);
  Address local() const;
  bool send(const Address& to, const std::string& bytes);
  // Waits up to timeout_s for a datagram; false when none came. A datagram longer than `max` is cut
  // to `max` bytes (so a caller with max = limit + 1 refuses it) and its true size is put in `size`.
  bool receive(std::string& bytes, Address& from, double timeout_s, std::size_t max = 65536, std::size_t* size = nullptr);

 private:
  int fd_ = -1;
};

}  // namespace ph::net
