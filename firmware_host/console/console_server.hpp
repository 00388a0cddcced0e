#pragma once
// The diagnostics console's HTTP server (issue 9), inside procamd, on cpp-httplib. It serves the
// bundled page (assets.hpp) and the JSON API of docs/console.md, reading only the ConsoleBackend.
//
// Safe by default: it binds 127.0.0.1. Binding any other address needs a token; then every request
// must carry it ("Authorization: Bearer TOKEN" or "?token=TOKEN"). Actions always need the token,
// so with no token configured the console is read-only. Request bodies are capped (413 beyond),
// each client address has a token-bucket rate limit (429 beyond), only the embedded assets are
// served and nothing a request says is ever run or opened as a path.
#include <cstdint>
#include <deque>
#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "firmware_host/console/console_backend.hpp"

namespace httplib {
class Server;
}

namespace procam::console {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (port() tells which)
  std::string token;
  std::size_t max_body_bytes = 4096;
  double rate_per_s = 50;  // sustained requests a second per client address
  double burst = 200;      // requests a client may send at once (a page load is about 20)
  std::size_t action_log = 200;
};

struct ActionLogEntry {
  std::string time_utc;  // ISO 8601
  std::int64_t frame = 0;
  std::string who, from;  // the person named in the request, the client address
  std::string action;
  std::map<std::string, std::string> args;
  std::string result;  // "ok" or the reason it was refused
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool isLoopbackHost(const std::string& host);

class ConsoleServer {
 public:
  // Binds and starts serving on a thread of its own. Errors name the option and value.
  static std::expected<std::unique_ptr<ConsoleServer>, std::string> start(ConsoleBackend& backend,
                                                                          ServerOptions options);
  ~ConsoleServer();  // stops and joins
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  int port() const { return port_; }
  const std::string& host() const { return options_.host; }
  std::vector<ActionLogEntry> actionLog() const;
  void stop();

 private:
  struct RateBucket {
    double tokens;
    std::int64_t last_ns;
  };
  ConsoleServer(ConsoleBackend& backend, ServerOptions options);
  void routes();
  bool allowRate(const std::string& client);
  void log(ActionLogEntry entry);

  ConsoleBackend& backend_;
  ServerOptions options_;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_ = 0;
  mutable std::mutex mu_;  // the rate buckets and the action log
  std::map<std::string, RateBucket> buckets_;
  std::deque<ActionLogEntry> log_;
};

}  // namespace procam::console
