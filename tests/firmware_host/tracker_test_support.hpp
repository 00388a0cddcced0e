#pragma once
// Helpers of the tracker tests: bytes as hex, and a UDP socket that sends datagrams to the
// tracker under test over loopback (sendto on loopback queues the datagram on the receiving
// socket before it returns, so a poll() afterwards sees it without any waiting).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

namespace procam::test {

inline std::string hexOf(std::span<const std::uint8_t> bytes) {
  std::string s;
  char buf[3];
  for (std::uint8_t b : bytes) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

class LoopbackSender {
 public:
  explicit LoopbackSender(int port) : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<std::uint16_t>(port));
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~LoopbackSender() {
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackSender(const LoopbackSender&) = delete;
  LoopbackSender& operator=(const LoopbackSender&) = delete;
  // True when the whole datagram went out.
  bool send(std::span<const std::uint8_t> bytes) const {
    return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to_),
                    sizeof to_) == static_cast<ssize_t>(bytes.size());
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

}  // namespace procam::test
