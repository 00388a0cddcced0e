#pragma once
// What the two console harnesses share: a real ConsoleServer (the routes, the token check, the
// action checks of firmware_host/console/console_server.cpp over Debian's cpp-httplib, whose
// request parser is compiled outside this build) on a loopback port, over a backend with two
// projectors, one camera and a viewer, and one connection per input: the bytes sent, the
// sending side shut, the answer read to its end. The rate limit is lifted so every input reaches
// the routes. An answer that never comes, or a 500 (an exception escaped a handler: the input
// was the client's fault, never the server's), stops the run as a finding.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "firmware_host/console/console_server.hpp"

namespace procam::fuzz {

inline constexpr const char* kConsoleToken = "fuzz-console-token";

class FuzzBackend : public console::ConsoleBackend {
 public:
  console::ConsoleStatus status() override {
    console::ConsoleStatus s;
    s.unit = "fuzz";
    s.mode = "display";
    s.projectors = {"wall", "desk"};
    s.cameras = {"cam"};
    s.viewer = true;
    return s;
  }
  sched::SlotPlan plan() override { return {}; }
  double frameRateHz() override { return 60; }
  console::LatencyView latency() override { return {}; }
  std::vector<console::TaskView> tasks() override { return {{.name = "decode"}}; }
  std::vector<console::CounterSample> counters() override { return {{}}; }
  std::vector<console::ResidualView> residuals() override { return {{.view = "cam pose 0"}}; }
  std::optional<std::string> image(console::ImageKind kind, int) override {
    if (kind == console::ImageKind::Depth) return std::nullopt;  // "not yet"
    return std::string("\x89PNG\r\n\x1a\n", 8);
  }
  std::expected<void, std::string> action(const console::ActionRequest& r) override {
    if (r.name == "calibrate") return std::unexpected("busy scanning");  // the 409 path
    return {};
  }
};

inline int consolePort() {
  static FuzzBackend backend;
  static std::unique_ptr<console::ConsoleServer> server = [] {
    console::ServerOptions o;
    o.port = 0;
    o.token = kConsoleToken;
    // Every limit that answers without reaching the routes (429, 503) lifted: the fuzzer should
    // spend its inputs on the parser, the routes and the checks.
    o.rate_per_s = 1e12;
    o.burst = 1e12;
    o.global_rate_per_s = 1e12;
    o.global_burst = 1e12;
    o.cpu_share = 1e6;  // a million CPUs: never empty
    o.cpu_burst = 1e6;
    auto s = console::ConsoleServer::start(backend, o);
    if (!s) {
      std::fprintf(stderr, "fuzz: %s\n", s.error().c_str());
      std::abort();
    }
    return std::move(*s);
  }();
  return server->port();
}

// The server's whole answer to `request` on a fresh connection. "{HOST}" in the request stands
// for the console's own address and port (the Host check refuses any other, and the port is
// chosen at start), so seeds and mutations get past it and reach the routes.
inline std::string exchange(std::string request) {
  const int port = consolePort();
  const std::string self = "127.0.0.1:" + std::to_string(port);
  for (auto at = request.find("{HOST}"); at != std::string::npos;
       at = request.find("{HOST}", at + self.size()))
    request.replace(at, 6, self);
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) std::abort();
  // The server's own read and write timeouts are 5 s: 20 s without a byte is a hang.
  timeval tv{20, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) std::abort();
  // The server may answer (413, 400) and close before reading everything: stop sending then.
  for (std::size_t sent = 0; sent < request.size();) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  shutdown(fd, SHUT_WR);
  std::string answer;
  char buf[4096];
  for (;;) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        std::fprintf(stderr, "fuzz: no answer from the console within 20 s\n");
        std::abort();
      }
      break;  // reset by the server
    }
    answer.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  return answer;
}

// Every status line in the answer (keep-alive may carry several): none may be a 500.
inline void checkNoServerError(const std::string& answer) {
  if (answer.find("HTTP/1.1 500") == std::string::npos) return;
  std::fprintf(stderr, "fuzz: the console answered 500:\n%s\n", answer.c_str());
  std::abort();
}

}  // namespace procam::fuzz
