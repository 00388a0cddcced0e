#pragma once
// The console's HTTP/1.1 connections (issue 20), under ConsoleServer's routes. One I/O thread
// reads and writes every connection without blocking (poll); a request is handed to a worker
// thread only once its head and body are all there, so a slow client holds a socket and a
// buffer, never a thread. Each request has a total deadline for its head and body from its first
// byte (a byte every few seconds no longer keeps it alive), each kept-alive connection an idle
// limit and a request count, and connections are capped per client and overall: beyond a cap a
// connection gets a ready-made 503 and is closed, at the cost of one accept and one send. The
// threads run at a low priority (nice) and within a CPU share (cpu_budget.hpp), so that a flood
// of requests takes CPU from the console and not from the unit.
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <expected>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "firmware_host/console/http_request_parser.hpp"

namespace procam::console {

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain";
  std::vector<std::pair<std::string, std::string>> headers;  // besides the three the server adds
  std::string body;
  bool close = false;  // close the connection after this response
};

struct HttpServiceOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: any free port
  HttpLimits limits;
  std::size_t max_connections = 64;
  std::size_t max_connections_per_client = 8;
  // A request's head and body must be in within this of its first byte (of the accept, for a
  // connection's first request): 408 and closed otherwise.
  std::chrono::milliseconds request_deadline{5000};
  std::chrono::milliseconds idle_timeout{5000};     // a kept-alive connection between requests
  std::chrono::milliseconds write_deadline{10000};  // for a whole response
  int max_requests_per_connection = 100;
  int worker_threads = 4;
  // The CPU the console may use (cpu_budget.hpp): CPU seconds a second on average and at once;
  // beyond, requests get 503 until the share has refilled.
  double cpu_share = 0.1;
  double cpu_burst = 0.5;
  int thread_nice = 19;  // the I/O and worker threads' nice value (0 to 19)
};

// The answer to a request (called on a worker thread), and the body of the service's own
// refusals (400, 408, 413, 503, ...).
using HttpHandler = std::function<HttpResponse(HttpRequest&)>;
using HttpErrorBody = std::function<HttpResponse(int status, const std::string& message)>;

const char* httpReason(int status);
// The client a request or connection is counted against: the IPv4 address, an IPv6 address's
// /64 (one host usually holds a whole /64).
std::string clientKeyOf(const std::string& address);

class HttpService {
 public:
  static std::expected<std::unique_ptr<HttpService>, std::string> start(HttpServiceOptions options,
                                                                        HttpHandler handler,
                                                                        HttpErrorBody error_body);
  ~HttpService();  // stops and joins
  HttpService(const HttpService&) = delete;
  HttpService& operator=(const HttpService&) = delete;

  int port() const;
  void stop();
  // The kernel thread ids of the I/O and worker threads (for checking their priority).
  std::vector<pid_t> threadIds() const;

  struct Impl;

 private:
  explicit HttpService(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::console
