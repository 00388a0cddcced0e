#pragma once
// The diagnostics console's HTTP server (issues 9 and 20), inside procamd. It serves the bundled
// page (assets.hpp) and the JSON API of docs/console.md, reading only the ConsoleBackend, over
// HttpService (http_service.hpp: deadlines, connection caps, low-priority threads).
//
// Safe by default: it binds 127.0.0.1 and answers only the Host names it is reached by
// (host_allow_list.hpp, 421 otherwise). Binding any other address needs a token; then every
// request must carry it ("Authorization: Bearer TOKEN", or "?token=TOKEN" for reads, so the page
// can be opened by its address). Actions always need the token, in the Authorization header only,
// with a JSON body (Content-Type application/json): a form on another site can send neither. With
// no token the console is read-only. Tokens are at least 16 printable ASCII characters without
// spaces. Requests are parsed strictly (http_request_parser.hpp), bodies are capped (413), each
// client and the whole server have token-bucket rate limits (rate_limiter.hpp, 429), only the
// embedded assets are served and nothing a request says is ever run or opened as a path.
#include <chrono>
#include <cstdint>
#include <deque>
#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "firmware_host/console/console_backend.hpp"
#include "firmware_host/console/http_service.hpp"
#include "firmware_host/console/rate_limiter.hpp"

namespace procam::console {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (port() tells which)
  std::string token;
  std::vector<std::string> host_names;  // more names clients reach it by (the Host header)
  std::size_t max_body_bytes = 4096;
  double rate_per_s = 50;          // sustained requests a second per client address
  double burst = 200;              // requests a client may send at once (a page load is about 20)
  double global_rate_per_s = 200;  // sustained requests a second, every client together
  double global_burst = 400;
  std::size_t rate_clients = 1024;  // clients whose buckets are kept
  std::size_t max_connections = 64;
  std::size_t max_connections_per_client = 8;
  std::chrono::milliseconds request_deadline{5000};  // head and body of one request
  std::chrono::milliseconds idle_timeout{5000};      // a kept-alive connection between requests
  int max_requests_per_connection = 100;
  int http_threads = 4;
  double cpu_share = 0.1;  // CPU seconds a second the HTTP threads may use (503 beyond)
  double cpu_burst = 0.5;  // CPU seconds at once (a page load)
  int thread_nice = 19;    // below the unit's threads (nice 0)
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
// What is wrong with a console token, or nothing: at least 16 printable ASCII characters, no
// spaces (a guessable or mistyped token is refused at start-up, not discovered in the field).
std::expected<void, std::string> checkToken(const std::string& token);
inline constexpr std::size_t kMinTokenLength = 16;

class ConsoleServer {
 public:
  // Binds and starts serving on threads of its own. Errors name the option and value.
  static std::expected<std::unique_ptr<ConsoleServer>, std::string> start(ConsoleBackend& backend,
                                                                          ServerOptions options);
  ~ConsoleServer();  // stops and joins
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  int port() const { return port_; }
  const std::string& host() const { return options_.host; }
  std::vector<ActionLogEntry> actionLog() const;
  // The HTTP threads' kernel ids (their priority is checked by the tests).
  std::vector<pid_t> threadIds() const;
  void stop();

  struct Routes;

 private:
  ConsoleServer(ConsoleBackend& backend, ServerOptions options);
  void routes();
  HttpResponse handle(HttpRequest& req);
  HttpResponse action(const HttpRequest& req);
  void log(ActionLogEntry entry);

  ConsoleBackend& backend_;
  ServerOptions options_;
  std::unique_ptr<Routes> routes_;
  std::unique_ptr<HttpService> http_;
  int port_ = 0;
  mutable std::mutex mu_;  // the rate limiter and the action log
  RateLimiter limiter_;
  std::deque<ActionLogEntry> log_;
};

}  // namespace procam::console
