#include "firmware_host/console/http_service.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "firmware_host/console/cpu_budget.hpp"

namespace procam::console {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

std::string serialize(const HttpResponse& r, bool head_only, bool close) {
  std::string out = "HTTP/1.1 " + std::to_string(r.status) + " " + httpReason(r.status) + "\r\n";
  out += "Content-Type: " + r.content_type + "\r\n";
  out += "Content-Length: " + std::to_string(r.body.size()) + "\r\n";
  out += close ? "Connection: close\r\n" : "Connection: keep-alive\r\n";
  for (const auto& [k, v] : r.headers) out += k + ": " + v + "\r\n";
  out += "\r\n";
  if (!head_only) out += r.body;
  return out;
}

std::string addressText(const sockaddr_storage& ss) {
  char buf[INET6_ADDRSTRLEN] = {};
  if (ss.ss_family == AF_INET) {
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in&>(ss).sin_addr, buf, sizeof buf);
  } else if (ss.ss_family == AF_INET6) {
    const auto& a6 = reinterpret_cast<const sockaddr_in6&>(ss).sin6_addr;
    if (IN6_IS_ADDR_V4MAPPED(&a6)) return inet_ntop(AF_INET, &a6.s6_addr[12], buf, sizeof buf);
    inet_ntop(AF_INET6, &a6, buf, sizeof buf);
  }
  return buf;
}

// Lowers this thread's priority (a thread's own nice value on Linux) and names it.
void becomeConsoleThread(int nice, const char* name) {
  setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice);
  pthread_setname_np(pthread_self(), name);
}

}  // namespace

const char* httpReason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 421:
      return "Misdirected Request";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Status";
  }
}

std::string clientKeyOf(const std::string& address) {
  in6_addr a6{};
  if (address.find(':') == std::string::npos || inet_pton(AF_INET6, address.c_str(), &a6) != 1)
    return address;
  std::memset(&a6.s6_addr[8], 0, 8);
  char buf[INET6_ADDRSTRLEN] = {};
  inet_ntop(AF_INET6, &a6, buf, sizeof buf);
  return std::string(buf) + "/64";
}

struct HttpService::Impl {
  enum class Phase { kReading, kBusy, kWriting };
  struct Conn {
    int fd = -1;
    std::string address, client;
    Phase phase = Phase::kReading;
    HttpRequestParser parser;
    bool request_started = false;  // a byte of the current request has come
    Clock::time_point deadline;
    std::string out;
    std::size_t sent = 0;
    bool close_after = false;
    int served = 0;
  };
  struct Job {
    int fd;
    HttpRequest request;
    bool close;
  };
  struct Done {
    int fd;
    std::string bytes;
    bool close;
  };

  HttpServiceOptions options;
  HttpHandler handler;
  HttpErrorBody error_body;
  int listen_fd = -1, wake_fd = -1, port = 0;
  std::string refusal_overall, refusal_client, refusal_busy, refusal_busy_close;  // ready-made 503s
  std::unique_ptr<CpuBudget> budget;
  std::unordered_map<int, Conn> conns;  // the I/O thread's alone
  std::map<std::string, std::size_t> per_client;
  std::atomic<bool> stopping{false};
  std::thread io;
  std::vector<std::thread> workers;
  std::mutex mu;  // jobs, done, tids
  std::condition_variable cv;
  std::deque<Job> jobs;
  std::deque<Done> done;
  std::vector<pid_t> tids;

  ~Impl() {
    for (auto& [fd, c] : conns) ::close(fd);
    if (listen_fd >= 0) ::close(listen_fd);
    if (wake_fd >= 0) ::close(wake_fd);
  }

  void registerThread(const char* name) {
    becomeConsoleThread(options.thread_nice, name);
    std::lock_guard lock(mu);
    tids.push_back(static_cast<pid_t>(::syscall(SYS_gettid)));
  }

  void wake() {
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(wake_fd, &one, sizeof one);
  }

  std::string errorBytes(int status, const std::string& message, bool close = true) {
    HttpResponse r = error_body(status, message);
    if (status == 503) r.headers.emplace_back("Retry-After", "1");
    return serialize(r, false, close);
  }

  void closeConn(int fd) {
    auto it = conns.find(fd);
    if (it == conns.end()) return;
    if (--per_client[it->second.client] == 0) per_client.erase(it->second.client);
    // Closing with unread bytes sends a reset, which can destroy the refusal the client has not
    // read yet (a 400 or 413 answered from the head): end our side first and drop what is there.
    ::shutdown(fd, SHUT_WR);
    char sink[4096];
    for (int i = 0; i < 16 && ::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
    }
    ::close(fd);
    conns.erase(it);
  }

  // Queues bytes for the I/O thread to write, then the connection closes or reads on.
  void respond(Conn& c, std::string bytes, bool close) {
    c.phase = Phase::kWriting;
    c.out = std::move(bytes);
    c.sent = 0;
    c.close_after = close;
    c.deadline = Clock::now() + options.write_deadline;
  }

  // After a response: the next request may already be buffered (pipelined).
  void readNext(Conn& c) {
    c.phase = Phase::kReading;
    c.request_started = false;
    c.deadline = Clock::now() + options.idle_timeout;
    advance(c, c.parser.parse());
  }

  void advance(Conn& c, HttpRequestParser::State s) {
    if (s == HttpRequestParser::State::kError) {
      respond(c, errorBytes(c.parser.error().status, c.parser.error().message), true);
      return;
    }
    if (!c.request_started && c.parser.started()) {
      c.request_started = true;
      c.deadline = Clock::now() + options.request_deadline;
    }
    if (s != HttpRequestParser::State::kComplete) return;
    HttpRequest req = c.parser.take();
    req.remote_addr = c.address;
    ++c.served;
    const bool close = !req.keepAlive() || c.served >= options.max_requests_per_connection;
    if (!budget->available(nowNs())) {  // over the CPU share: the refusal costs next to nothing
      respond(c, close ? refusal_busy_close : refusal_busy, close);
      return;
    }
    c.phase = Phase::kBusy;
    {
      std::lock_guard lock(mu);
      jobs.push_back({c.fd, std::move(req), close});
    }
    cv.notify_one();
  }

  void acceptAll() {
    for (;;) {
      sockaddr_storage ss{};
      socklen_t len = sizeof ss;
      const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&ss), &len,
                               SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;  // EAGAIN, or out of descriptors: the backlog waits
      const std::string address = addressText(ss);
      const std::string client = clientKeyOf(address);
      const std::string* refusal = nullptr;
      if (conns.size() >= options.max_connections)
        refusal = &refusal_overall;
      else if (per_client[client] >= options.max_connections_per_client)
        refusal = &refusal_client;
      if (refusal) {
        if (per_client[client] == 0) per_client.erase(client);
        [[maybe_unused]] auto n =
            ::send(fd, refusal->data(), refusal->size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        ::close(fd);
        continue;
      }
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      ++per_client[client];
      Conn& c = conns[fd];
      c.fd = fd;
      c.address = address;
      c.client = client;
      c.parser = HttpRequestParser(options.limits);
      c.deadline = Clock::now() + options.request_deadline;
    }
  }

  // Returns false when the connection is finished with.
  bool readFrom(Conn& c) {
    char buf[16384];
    for (int round = 0; round < 8 && c.phase == Phase::kReading; ++round) {
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n == 0) return false;
      if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
      advance(c, c.parser.feed({buf, static_cast<std::size_t>(n)}));
    }
    return true;
  }

  bool writeTo(Conn& c) {
    while (c.sent < c.out.size()) {
      const ssize_t n = ::send(c.fd, c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL);
      if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
      c.sent += static_cast<std::size_t>(n);
    }
    if (c.close_after) return false;
    c.out.clear();
    readNext(c);
    return true;
  }

  void takeDone() {
    std::deque<Done> ready;
    {
      std::lock_guard lock(mu);
      ready.swap(done);
    }
    for (auto& d : ready) {
      auto it = conns.find(d.fd);
      if (it == conns.end()) continue;
      respond(it->second, std::move(d.bytes), d.close);
      if (!writeTo(it->second)) closeConn(d.fd);  // most answers fit the socket at once
    }
  }

  void ioLoop() {
    registerThread("console-io");
    std::vector<pollfd> fds;
    double cpu = CpuBudget::threadCpuSeconds();
    while (!stopping) {
      const double was = cpu;
      cpu = CpuBudget::threadCpuSeconds();
      budget->spend(cpu - was);
      fds.clear();
      fds.push_back({wake_fd, POLLIN, 0});
      fds.push_back({listen_fd, POLLIN, 0});
      auto next = Clock::now() + std::chrono::seconds(1);
      for (auto& [fd, c] : conns) {
        if (c.phase == Phase::kBusy) continue;
        fds.push_back({fd, static_cast<short>(c.phase == Phase::kReading ? POLLIN : POLLOUT), 0});
        next = std::min(next, c.deadline);
      }
      const auto wait = std::chrono::ceil<std::chrono::milliseconds>(next - Clock::now());
      ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long>(0, wait.count())));
      if (fds[0].revents) {
        std::uint64_t n;
        [[maybe_unused]] auto r = ::read(wake_fd, &n, sizeof n);
      }
      takeDone();
      if (fds[1].revents) acceptAll();
      for (std::size_t i = 2; i < fds.size(); ++i) {
        if (!fds[i].revents) continue;
        auto it = conns.find(fds[i].fd);
        if (it == conns.end()) continue;
        Conn& c = it->second;
        const bool keep = c.phase == Phase::kReading   ? readFrom(c)
                          : c.phase == Phase::kWriting ? writeTo(c)
                                                       : true;
        if (!keep || (fds[i].revents & (POLLERR | POLLNVAL))) closeConn(fds[i].fd);
      }
      expire();
    }
  }

  // A request past its deadline gets 408 (then the connection closes); an idle connection, or
  // one whose response is not being read, is closed.
  void expire() {
    const auto now = Clock::now();
    std::vector<int> dead;
    for (auto& [fd, c] : conns) {
      if (c.phase == Phase::kBusy || now < c.deadline) continue;
      if (c.phase == Phase::kReading && c.request_started) {
        respond(c,
                errorBytes(408, "request timeout: a request's head and body must arrive within " +
                                    std::to_string(options.request_deadline.count()) + " ms"),
                true);
        if (!writeTo(c)) dead.push_back(fd);
      } else {
        dead.push_back(fd);
      }
    }
    for (int fd : dead) closeConn(fd);
  }

  void workerLoop() {
    registerThread("console-http");
    for (;;) {
      Job job;
      {
        std::unique_lock lock(mu);
        cv.wait(lock, [&] { return stopping || !jobs.empty(); });
        if (stopping) return;
        job = std::move(jobs.front());
        jobs.pop_front();
      }
      const double cpu_before = CpuBudget::threadCpuSeconds();
      HttpResponse r;
      try {
        r = handler(job.request);
      } catch (const std::exception& e) {
        r = error_body(500, std::string("console: internal error: ") + e.what());
      } catch (...) {
        r = error_body(500, "console: internal error");
      }
      const bool close = job.close || r.close;
      std::string bytes = serialize(r, job.request.method == "HEAD", close);
      budget->spend(CpuBudget::threadCpuSeconds() - cpu_before);
      {
        std::lock_guard lock(mu);
        done.push_back({job.fd, std::move(bytes), close});
      }
      wake();
    }
  }
};

HttpService::HttpService(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::expected<std::unique_ptr<HttpService>, std::string> HttpService::start(
    HttpServiceOptions options, HttpHandler handler, HttpErrorBody error_body) {
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  impl->handler = std::move(handler);
  impl->error_body = std::move(error_body);
  const auto& o = impl->options;
  if (o.max_connections == 0 || o.max_connections_per_client == 0 || o.worker_threads < 1 ||
      o.max_requests_per_connection < 1 || o.request_deadline.count() <= 0 ||
      o.idle_timeout.count() <= 0 || o.write_deadline.count() <= 0 || o.thread_nice < 0 ||
      o.thread_nice > 19 || !(o.cpu_share > 0) || !(o.cpu_burst > 0))
    return std::unexpected(
        "console: connection limits: expected at least one connection, client connection, worker "
        "thread and request a connection, deadlines over 0 ms, a CPU share and burst over 0 and "
        "a nice value 0 to 19");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string port_text = std::to_string(o.port);
  if (::getaddrinfo(o.host.c_str(), port_text.c_str(), &hints, &found) != 0 || !found)
    return std::unexpected("console: bind address '" + o.host + "': not an address here");
  const int fd = ::socket(found->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  if (fd >= 0) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const bool bound =
      fd >= 0 && ::bind(fd, found->ai_addr, found->ai_addrlen) == 0 && ::listen(fd, 128) == 0;
  ::freeaddrinfo(found);
  if (!bound) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return std::unexpected("console: cannot bind " + o.host + ":" + port_text + " (" + why + ")");
  }
  impl->listen_fd = fd;
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&ss), &len);
  impl->port = ntohs(ss.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6&>(ss).sin6_port
                                              : reinterpret_cast<sockaddr_in&>(ss).sin_port);
  impl->wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  impl->refusal_overall = impl->errorBytes(503, "too many connections: the console serves " +
                                                    std::to_string(o.max_connections) + " at once");
  impl->refusal_client =
      impl->errorBytes(503, "too many connections from this client: at most " +
                                std::to_string(o.max_connections_per_client) + " at once");
  // Keep-alive: a client that waits for the share to refill need not reconnect.
  const std::string busy =
      "the console is busy: it answers within " +
      // Clamped: a share set far above the machine (tests lift it) must
      // not overflow the int the message prints.
      std::to_string(static_cast<int>(std::clamp(o.cpu_share * 100 + 0.5, 0.0, 1e6))) +
      " % of a CPU so that the unit keeps the rest; try again in a second";
  impl->refusal_busy = impl->errorBytes(503, busy, false);
  impl->refusal_busy_close = impl->errorBytes(503, busy, true);
  impl->budget = std::make_unique<CpuBudget>(o.cpu_share, o.cpu_burst);
  Impl* p = impl.get();
  for (int i = 0; i < o.worker_threads; ++i) impl->workers.emplace_back([p] { p->workerLoop(); });
  impl->io = std::thread([p] { p->ioLoop(); });
  return std::unique_ptr<HttpService>(new HttpService(std::move(impl)));
}

HttpService::~HttpService() {
  stop();
}

int HttpService::port() const {
  return impl_->port;
}

void HttpService::stop() {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  { std::lock_guard lock(impl_->mu); }  // a worker between its check and its wait sees the flag
  impl_->wake();
  impl_->cv.notify_all();
  if (impl_->io.joinable()) impl_->io.join();
  for (auto& t : impl_->workers)
    if (t.joinable()) t.join();
}

std::vector<pid_t> HttpService::threadIds() const {
  std::lock_guard lock(impl_->mu);
  return impl_->tids;
}

}  // namespace procam::console
