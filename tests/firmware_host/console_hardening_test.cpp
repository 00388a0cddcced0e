// The console as a hardened service (issue 20), over real sockets against the real server: slow
// clients cannot take its threads, connections are capped per client and overall, keep-alive
// connections are limited, the global rate limit holds whatever the spread of source addresses,
// the Host header is checked, actions need the token in the header and a JSON body, tokens are
// checked at start-up, and HTTP is parsed strictly. Deadlines are set short so the tests are
// quick; no assertion is about time (the guards only keep a failing test from hanging).
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/cpu_budget.hpp"
#include "tests/firmware_host/console_socket_client.hpp"
#include "tests/firmware_host/console_static_backend.hpp"
#include "tests/support/run_command.hpp"

namespace procam::console {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using wire::connectFrom;
using wire::getRequest;
using wire::readAnswer;
using wire::request;
using wire::sendAll;

constexpr const char* kHardToken = "hardening-token-16";

class Hardened : public ::testing::Test {
 protected:
  void startWith(ServerOptions o) {
    o.port = 0;
    auto s = ConsoleServer::start(backend_, std::move(o));
    ASSERT_TRUE(s) << s.error();
    server_ = std::move(*s);
    port_ = server_->port();
  }
  std::string get(const std::string& path, const std::string& extra = "") {
    return getRequest(port_, path, extra);
  }
  std::string action(const std::string& target, const std::string& headers,
                     const std::string& body = R"({"action":"pause","who":"ana"})") {
    return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) + "\r\n" +
           headers + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  }
  static std::string errorOf(const wire::RawAnswer& a) {
    auto j = json::parse(a.body, nullptr, false);
    return j.is_object() && j.contains("error") ? j["error"].get<std::string>() : a.body;
  }

  StaticBackend backend_;
  std::unique_ptr<ConsoleServer> server_;
  int port_ = 0;
};

TEST_F(Hardened, SlowClientsDoNotBlockANormalClientAndTimeOutWhileTrickling) {
  ServerOptions o;
  o.request_deadline = 400ms;
  o.http_threads = 2;
  o.max_connections_per_client = 32;
  startWith(o);
  // Twelve half-open requests (more than the old server's eight threads), a byte at a time.
  std::vector<int> slow;
  for (int i = 0; i < 12; ++i) {
    const int fd = connectFrom(port_, "127.0.0.2", 100);
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(sendAll(fd, "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
    slow.push_back(fd);
  }
  // A normal client is answered while they trickle.
  for (int fd : slow) sendAll(fd, "X");
  const auto normal = request(port_, get("/api/status"));
  EXPECT_EQ(normal.status, 200) << normal.head;
  // Each slow request gets 408 even though it keeps sending: its deadline counts from its first
  // byte, not from its last. 100 rounds of 50 ms only guard against a hang.
  std::vector<int> status(slow.size(), 0);
  for (int round = 0; round < 100; ++round) {
    bool all = true;
    for (std::size_t i = 0; i < slow.size(); ++i) {
      if (status[i] != 0) continue;
      sendAll(slow[i], "X");
      const auto a = readAnswer(slow[i]);  // 100 ms receive guard
      if (a.status != 0) status[i] = a.status;
      all = all && status[i] != 0;
    }
    if (all) break;
  }
  for (std::size_t i = 0; i < slow.size(); ++i) {
    EXPECT_EQ(status[i], 408) << "slow connection " << i;
    EXPECT_TRUE(wire::closedByServer(slow[i])) << i;
    ::close(slow[i]);
  }
}

TEST_F(Hardened, ConnectionsAreCappedPerClientAndOverall) {
  ServerOptions o;
  o.max_connections_per_client = 3;
  o.max_connections = 5;
  startWith(o);
  std::vector<int> held;
  for (int i = 0; i < 3; ++i) held.push_back(connectFrom(port_, "127.0.0.2"));
  // The fourth from the same client: a ready-made 503, then closed.
  const auto fourth = request(port_, get("/api/status"), "127.0.0.2", true);
  EXPECT_EQ(fourth.status, 503);
  EXPECT_NE(errorOf(fourth).find("too many connections from this client: at most 3"),
            std::string::npos)
      << fourth.body;
  EXPECT_TRUE(fourth.closed_after);
  // Another client still gets in, up to the overall cap of 5.
  for (int i = 0; i < 2; ++i) held.push_back(connectFrom(port_, "127.0.0.3"));
  const auto a = request(port_, get("/api/status"), "127.0.0.4");
  EXPECT_EQ(a.status, 503);
  EXPECT_NE(errorOf(a).find("the console serves 5 at once"), std::string::npos) << a.body;
  // A held connection is still served, and once one closes, another client is let in.
  ASSERT_TRUE(sendAll(held[0], get("/api/status")));
  EXPECT_EQ(readAnswer(held[0]).status, 200);
  ::close(held.back());
  held.pop_back();
  int status = 0;
  for (int i = 0; i < 100 && status != 200; ++i) {  // until the server has seen the close
    status = request(port_, get("/api/status"), "127.0.0.4").status;
    if (status != 200) std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(status, 200);
  for (int fd : held) ::close(fd);
}

TEST_F(Hardened, KeepAliveConnectionsHaveARequestCountAndAnIdleLimit) {
  ServerOptions o;
  o.max_requests_per_connection = 3;
  o.idle_timeout = 200ms;
  startWith(o);
  const int fd = connectFrom(port_);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(sendAll(fd, get("/api/status")));
    const auto a = readAnswer(fd, i == 2);
    EXPECT_EQ(a.status, 200) << i;
    EXPECT_EQ(a.head.find("Connection: close") != std::string::npos, i == 2) << a.head;
    if (i == 2) {
      EXPECT_TRUE(a.closed_after);
    }
  }
  ::close(fd);
  // Idle after one answer: the server closes it (the 5 s receive guard is far beyond 200 ms).
  const int idle = connectFrom(port_);
  ASSERT_TRUE(sendAll(idle, get("/api/status")));
  const auto a = readAnswer(idle, true);
  EXPECT_EQ(a.status, 200);
  EXPECT_TRUE(a.closed_after);
  ::close(idle);
}

TEST_F(Hardened, TheGlobalBucketHoldsAcrossManySourceAddresses) {
  ServerOptions o;
  o.burst = 5;
  o.rate_per_s = 0.01;  // nothing refills during the test
  o.global_burst = 50;
  o.global_rate_per_s = 0.01;
  startWith(o);
  // 200 clients, one request each: each has a full bucket of its own, but together only the
  // global burst is served.
  int ok = 0, limited = 0;
  for (int i = 0; i < 200; ++i) {
    const std::string from =
        "127.0." + std::to_string(1 + i / 250) + "." + std::to_string(1 + i % 250);
    const auto a = request(port_, get("/api/status", "Connection: close\r\n"), from);
    if (a.status == 200) ++ok;
    if (a.status == 429) {
      ++limited;
      EXPECT_NE(errorOf(a).find("from all clients together"), std::string::npos) << a.body;
    }
  }
  EXPECT_EQ(ok, 50);
  EXPECT_EQ(limited, 150);
}

TEST_F(Hardened, AThrottledClientStaysThrottledHoweverManyClientsCome) {
  ServerOptions o;
  o.burst = 2;
  o.rate_per_s = 0.01;
  o.rate_clients = 8;  // the table the 1,024-client clearing used to reset
  startWith(o);
  const std::string close = "Connection: close\r\n";
  for (int i = 0; i < 2; ++i)
    EXPECT_EQ(request(port_, get("/api/status", close), "127.0.9.1").status, 200);
  EXPECT_EQ(request(port_, get("/api/status", close), "127.0.9.1").status, 429);
  for (int i = 0; i < 40; ++i)
    request(port_, get("/api/status", close), "127.0.10." + std::to_string(i + 1));
  const auto again = request(port_, get("/api/status", close), "127.0.9.1");
  EXPECT_EQ(again.status, 429);
  EXPECT_NE(errorOf(again).find("too many requests from 127.0.9.1"), std::string::npos)
      << again.body;
}

TEST_F(Hardened, OnlyTheConsolesOwnHostNamesAreAnswered) {
  ServerOptions o;
  o.host_names = {"unit7.local"};
  startWith(o);
  const std::string p = std::to_string(port_);
  auto withHost = [&](const std::string& host, const std::string& path = "/api/status") {
    return request(port_, "GET " + path + " HTTP/1.1\r\nHost: " + host + "\r\n\r\n");
  };
  EXPECT_EQ(withHost("127.0.0.1:" + p).status, 200);
  EXPECT_EQ(withHost("localhost:" + p).status, 200);
  EXPECT_EQ(withHost("LocalHost:" + p).status, 200);
  EXPECT_EQ(withHost("unit7.local:" + p).status, 200);
  // A rebinding attacker's name, pictures included; the right name on another port.
  const auto evil = withHost("attacker.example:" + p);
  EXPECT_EQ(evil.status, 421);
  EXPECT_NE(errorOf(evil).find("Host 'attacker.example:" + p + "' is not a name of this console"),
            std::string::npos)
      << evil.body;
  EXPECT_EQ(withHost("attacker.example:" + p, "/api/image/capture/0").status, 421);
  EXPECT_EQ(withHost("127.0.0.1:1").status, 421);
  EXPECT_EQ(withHost("127.0.0.1").status, 421);                               // port 80
  EXPECT_EQ(request(port_, "GET /api/status HTTP/1.1\r\n\r\n").status, 400);  // no Host
}

TEST_F(Hardened, ActionsNeedTheBearerHeaderAndAJsonBody) {
  ServerOptions o;
  o.token = kHardToken;
  startWith(o);
  const std::string bearer = std::string("Authorization: Bearer ") + kHardToken + "\r\n";
  // What a cross-site form can send: the token in the address, a text/plain body.
  const auto form = request(port_, action(std::string("/api/action?token=") + kHardToken,
                                          "Content-Type: text/plain\r\n"));
  EXPECT_EQ(form.status, 401);
  EXPECT_NE(errorOf(form).find("not in the address (?token=)"), std::string::npos) << form.body;
  // The address token is refused even with the header right.
  EXPECT_EQ(request(port_, action(std::string("/api/action?token=") + kHardToken,
                                  bearer + "Content-Type: application/json\r\n"))
                .status,
            401);
  for (const char* type :
       {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x"}) {
    const auto a = request(port_, action("/api/action", bearer + "Content-Type: " + type + "\r\n"));
    EXPECT_EQ(a.status, 415) << type;
    EXPECT_NE(errorOf(a).find("expected Content-Type application/json"), std::string::npos);
  }
  EXPECT_EQ(request(port_, action("/api/action", bearer)).status, 415);  // no type at all
  EXPECT_EQ(request(port_, action("/api/action", "Content-Type: application/json\r\n")).status,
            401);
  EXPECT_EQ(
      request(port_, action("/api/action", bearer + "Content-Type: application/json\r\n")).status,
      200);
  EXPECT_EQ(request(port_, action("/api/action",
                                  bearer + "Content-Type: application/json; charset=utf-8\r\n"))
                .status,
            200);
  EXPECT_EQ(server_->actionLog().size(), 2u);
}

TEST_F(Hardened, TokensAreAtLeastSixteenPrintableAsciiCharacters) {
  ServerOptions o;
  o.port = 0;
  for (const std::string& bad :
       {std::string(16, ' '), std::string("\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9"),
        std::string("\xc3\xa9", 2) + "abcdefghijklmnop", std::string("abcdefgh\nijklmnop"),
        std::string("abcdefgh ijklmnop"), std::string("fifteen-chars-x")}) {
    o.token = bad;
    auto s = ConsoleServer::start(backend_, o);
    ASSERT_FALSE(s) << "accepted '" << bad << "'";
    EXPECT_NE(s.error().find("console token: expected at least 16 printable ASCII characters "
                             "without spaces"),
              std::string::npos)
        << s.error();
  }
  o.token = "sixteen-chars-ok";
  EXPECT_TRUE(ConsoleServer::start(backend_, o));
}

TEST_F(Hardened, ProcamdRefusesAShortTokenAndABadHostNameAtStart) {
  const std::string procamd = PROCAMD_BIN;
  const auto r =
      procam::test::runCommand(procamd + " --simulate --mode console --console-token secret8x");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--console-token: expected at least 16 printable ASCII characters without "
                       "spaces (given: 8 bytes)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("secret8x"), std::string::npos) << "the message shows the token: " << r.out;
  const auto h =
      procam::test::runCommand(procamd + " --simulate --mode console --console-host 'a b'");
  EXPECT_EQ(h.exit_code, 2) << h.out;
  EXPECT_NE(h.out.find("--console-host 'a b': expected host names"), std::string::npos) << h.out;
  const auto help = procam::test::runCommand(procamd + " --help");
  EXPECT_NE(help.out.find("--console-host"), std::string::npos) << help.out;
}

TEST_F(Hardened, HttpIsParsedStrictly) {
  startWith({});
  auto one = [&](const std::string& extra, const std::string& body = "",
                 const std::string& method = "GET") {
    return request(port_,
                   method + " /api/status HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) +
                       "\r\n" + extra + "\r\n" + body,
                   "127.0.0.1", true);
  };
  const auto twice = one("Content-Length: 2\r\nContent-Length: 3\r\n", "abc", "POST");
  EXPECT_EQ(twice.status, 400);
  EXPECT_NE(errorOf(twice).find("more than one Content-Length"), std::string::npos);
  EXPECT_TRUE(twice.closed_after);
  EXPECT_EQ(one("Content-Length: 3\r\nContent-Length: 3\r\n", "abc", "POST").status, 400);
  // A GET announcing a 1 MB body: refused from its head, the body never read.
  const auto big = one("Content-Length: 1048576\r\n");
  EXPECT_EQ(big.status, 400);
  EXPECT_NE(errorOf(big).find("GET takes no body"), std::string::npos) << big.body;
  EXPECT_EQ(one("Content-Length: 5\r\n", "hello").status, 400);
  EXPECT_EQ(one("Content-Length: 5\r\n", "hello", "HEAD").status, 400);
  EXPECT_EQ(one("Content-Length: 0\r\n").status, 200);
  const auto chunked = one("Transfer-Encoding: chunked\r\n", "0\r\n\r\n", "POST");
  EXPECT_EQ(chunked.status, 501);
  EXPECT_TRUE(chunked.closed_after);
  EXPECT_EQ(one("Content-Length: -1\r\n", "", "POST").status, 400);
  EXPECT_EQ(one("", "", "POST").status, 411);
  EXPECT_EQ(request(port_, "GET /api/status HTTP/2.0\r\nHost: x\r\n\r\n").status, 505);
  EXPECT_EQ(request(port_, "GET /api/status HTTP/1.1\nHost: 127.0.0.1\n\n").status, 400);
  // HEAD answers like GET, without the body (its Content-Length is the GET's).
  const int fd = connectFrom(port_);
  ASSERT_TRUE(sendAll(fd, "HEAD /api/status HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) +
                              "\r\nConnection: close\r\n\r\n"));
  const std::string head = wire::readAll(fd);
  ::close(fd);
  EXPECT_TRUE(head.starts_with("HTTP/1.1 200 OK\r\n")) << head;
  EXPECT_TRUE(head.ends_with("\r\n\r\n")) << head;
  EXPECT_EQ(head.find("Content-Length: 0\r\n"), std::string::npos) << head;
}

// A backend whose status costs 20 ms of CPU (as /api/plan costs the default unit about 16).
class CostlyBackend final : public ConsoleBackend {
 public:
  ConsoleStatus status() override {
    const double t0 = CpuBudget::threadCpuSeconds();
    volatile double x = 0;
    while (CpuBudget::threadCpuSeconds() - t0 < 0.02) x = x + 1;
    return inner_.status();
  }
  sched::SlotPlan plan() override { return {}; }
  double frameRateHz() override { return 60; }
  LatencyView latency() override { return {}; }
  std::vector<TaskView> tasks() override { return {}; }
  std::vector<CounterSample> counters() override { return {}; }
  std::vector<ResidualView> residuals() override { return {}; }
  std::optional<std::string> image(ImageKind, int) override { return std::nullopt; }
  std::expected<void, std::string> action(const ActionRequest&) override { return {}; }

 private:
  StaticBackend inner_;
};

TEST(HardenedCpu, RequestsBeyondTheCpuShareGetAReadyMade503) {
  CostlyBackend b;
  ServerOptions o;
  o.port = 0;
  o.cpu_share = 0.001;  // a millisecond a second: nothing refills during the test
  o.cpu_burst = 0.05;   // two or three 20 ms answers
  auto s = ConsoleServer::start(b, o);
  ASSERT_TRUE(s) << s.error();
  const int port = (*s)->port();
  const int fd = connectFrom(port);
  int ok = 0, busy = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(sendAll(fd, getRequest(port, "/api/status")));
    const auto a = readAnswer(fd);
    ok += a.status == 200;
    if (a.status == 503) {
      ++busy;
      EXPECT_NE(a.body.find("the console is busy"), std::string::npos) << a.body;
      EXPECT_NE(a.head.find("Retry-After: 1"), std::string::npos) << a.head;
      EXPECT_NE(a.head.find("Connection: keep-alive"), std::string::npos) << a.head;
    }
  }
  ::close(fd);
  EXPECT_GE(ok, 2);
  EXPECT_LE(ok, 4);  // the burst, and the answer that overdrew it
  EXPECT_EQ(ok + busy, 10);
}

// The HTTP threads run below the unit (nice 0): a flood takes CPU from them, not from the frames.
TEST_F(Hardened, HttpThreadsRunAtTheLowestPriority) {
  ServerOptions o;
  o.http_threads = 3;
  startWith(o);
  std::vector<pid_t> tids;
  for (int i = 0; i < 500 && tids.size() < 4; ++i) {  // the threads register as they start
    tids = server_->threadIds();
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_EQ(tids.size(), 4u);  // the I/O thread and three workers
  for (pid_t tid : tids) {
    errno = 0;
    EXPECT_EQ(getpriority(PRIO_PROCESS, static_cast<id_t>(tid)), 19) << tid;
    std::ifstream comm("/proc/self/task/" + std::to_string(tid) + "/comm");
    std::string name;
    std::getline(comm, name);
    EXPECT_TRUE(name == "console-io" || name == "console-http") << name;
  }
  // The caller's own priority is untouched.
  EXPECT_EQ(getpriority(PRIO_PROCESS, 0), 0);
}

}  // namespace
}  // namespace procam::console
