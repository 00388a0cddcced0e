// The console's request parser, rate limiter and Host allow-list on their own (issue 20): the
// rules the socket tests (console_hardening_test) meet through the server, case by case.
#include <string>

#include <gtest/gtest.h>

#include "firmware_host/console/cpu_budget.hpp"
#include "firmware_host/console/host_allow_list.hpp"
#include "firmware_host/console/http_request_parser.hpp"
#include "firmware_host/console/http_service.hpp"
#include "firmware_host/console/rate_limiter.hpp"

namespace procam::console {
namespace {

using State = HttpRequestParser::State;

HttpRequestParser::Error refusal(const std::string& bytes, HttpLimits limits = {}) {
  HttpRequestParser p(limits);
  EXPECT_EQ(p.feed(bytes), State::kError) << bytes;
  return p.error();
}

TEST(HttpRequestParser, ReadsARequestInPiecesAndKeepsTheNextOne) {
  HttpRequestParser p;
  const std::string two =
      "POST /api/action?token=a%20b&x=1+2 HTTP/1.1\r\nHost: h:1\r\nContent-Type: "
      "application/json\r\nContent-Length: 4\r\n\r\n{\"a\"GET /%61pi HTTP/1.1\r\nHost: h\r\n\r\n";
  for (std::size_t i = 0; i + 1 < 70; ++i) ASSERT_EQ(p.feed(two.substr(i, 1)), State::kNeedMore);
  ASSERT_EQ(p.feed(two.substr(69)), State::kComplete);
  HttpRequest r = p.take();
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.path, "/api/action");
  EXPECT_EQ(r.param("token"), "a b");
  EXPECT_EQ(r.param("x"), "1 2");
  EXPECT_EQ(r.header("content-type"), "application/json");
  EXPECT_EQ(r.body, "{\"a\"");
  EXPECT_TRUE(r.keepAlive());
  ASSERT_EQ(p.parse(), State::kComplete);  // the pipelined one was already there
  r = p.take();
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.path, "/api");
  EXPECT_TRUE(r.body.empty());
  EXPECT_FALSE(p.started());
}

TEST(HttpRequestParser, RefusesWhatCouldBeReadTwoWays) {
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n").message,
            "bad request: more than one Content-Length");
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nContent-Length: 2\r\ncontent-length: 2\r\n\r\n").status,
            400);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nContent-Length: 1, 1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nContent-Length: +1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n").status, 501);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nTransfer-Encoding: identity\r\n\r\n").status, 501);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nContent-Length: 1\r\n\r\nx").message,
            "bad request: GET takes no body");
  EXPECT_EQ(refusal("HEAD / HTTP/1.1\r\nContent-Length: 1000000\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET / HTTP/1.1\nHost: h\n\n").status, 400);          // bare LF
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nHost: h\n\r\n\r\n").status, 400);  // one bare LF
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nA: b\r\n  folded\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nHost : h\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nA: b\x01\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET  / HTTP/1.1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET http://x/ HTTP/1.1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET /%zz HTTP/1.1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET /%00 HTTP/1.1\r\n\r\n").status, 400);
  EXPECT_EQ(refusal("GET / HTTP/2.0\r\n\r\n").status, 505);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\n\r\n").status, 411);
}

TEST(HttpRequestParser, LimitsTheHeadAndTheBody) {
  HttpLimits l;
  l.max_target = 100;
  l.max_head = 300;
  l.max_headers = 3;
  l.max_body = 10;
  EXPECT_EQ(refusal("GET /" + std::string(200, 'a'), l).status, 414);
  EXPECT_EQ(refusal("GET /" + std::string(150, 'a') + " HTTP/1.1\r\n\r\n", l).status, 414);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nA: " + std::string(400, 'a'), l).status, 431);
  EXPECT_EQ(refusal("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\nD: 4\r\n\r\n", l).status, 431);
  EXPECT_EQ(refusal("POST / HTTP/1.1\r\nContent-Length: 11\r\n\r\n", l).status, 413);
  HttpRequestParser p(l);
  EXPECT_EQ(p.feed("POST / HTTP/1.1\r\nContent-Length: 10\r\n\r\n0123456789"), State::kComplete);
}

TEST(HttpRequestParser, ConnectionCloseAndHttp10) {
  HttpRequestParser p;
  ASSERT_EQ(p.feed("GET / HTTP/1.1\r\nConnection: close\r\n\r\n"), State::kComplete);
  EXPECT_FALSE(p.take().keepAlive());
  ASSERT_EQ(p.feed("GET / HTTP/1.0\r\n\r\n"), State::kComplete);
  EXPECT_FALSE(p.take().keepAlive());
  ASSERT_EQ(p.feed("GET / HTTP/1.0\r\nConnection: keep-alive\r\n\r\n"), State::kComplete);
  EXPECT_TRUE(p.take().keepAlive());
}

constexpr std::int64_t kSecond = 1'000'000'000;

TEST(RateLimiter, TheGlobalBucketHoldsWhateverTheSpreadOfClients) {
  RateLimits l;
  l.client_burst = 5;
  l.client_rate_per_s = 1;
  l.global_burst = 100;
  l.global_rate_per_s = 10;
  RateLimiter r(l);
  int allowed = 0;
  for (int i = 0; i < 600; ++i)
    allowed += r.allow("127.0." + std::to_string(i / 200) + "." + std::to_string(i % 200), 0) ==
               RateLimiter::Verdict::kAllowed;
  EXPECT_EQ(allowed, 100);
  EXPECT_EQ(r.allow("10.0.0.1", 0), RateLimiter::Verdict::kGlobalLimited);
  // A second later: ten more, whoever asks.
  allowed = 0;
  for (int i = 0; i < 50; ++i)
    allowed += r.allow("10.1.0." + std::to_string(i), kSecond) == RateLimiter::Verdict::kAllowed;
  EXPECT_EQ(allowed, 10);
}

TEST(RateLimiter, AFullTableKeepsThrottledClientsAndDropsRefilledOnes) {
  RateLimits l;
  l.client_burst = 2;
  l.client_rate_per_s = 1;
  l.global_burst = 1e9;
  l.global_rate_per_s = 1e9;
  l.max_clients = 4;
  RateLimiter r(l);
  EXPECT_EQ(r.allow("a", 0), RateLimiter::Verdict::kAllowed);
  EXPECT_EQ(r.allow("a", 0), RateLimiter::Verdict::kAllowed);
  EXPECT_EQ(r.allow("a", 0), RateLimiter::Verdict::kClientLimited);
  for (const char* c : {"b", "c", "d"}) EXPECT_EQ(r.allow(c, 0), RateLimiter::Verdict::kAllowed);
  // Every client still draws on its bucket: a newcomer waits, and "a" is not forgotten.
  EXPECT_EQ(r.allow("e", 0), RateLimiter::Verdict::kTooManyClients);
  EXPECT_EQ(r.allow("a", 0), RateLimiter::Verdict::kClientLimited);
  EXPECT_EQ(r.clients(), 4u);
  // Two seconds on every bucket has refilled: the least recently seen ("b") makes room.
  EXPECT_EQ(r.allow("e", 2 * kSecond), RateLimiter::Verdict::kAllowed);
  EXPECT_EQ(r.clients(), 4u);
  EXPECT_EQ(r.allow("a", 2 * kSecond), RateLimiter::Verdict::kAllowed);
}

TEST(CpuBudget, SpentCpuIsPaidBackAtTheShare) {
  CpuBudget b(0.1, 0.5);  // a tenth of a CPU, half a CPU second at once
  EXPECT_TRUE(b.available(0));
  b.spend(0.7);  // an answer may cost more than was left: the debt is paid first
  EXPECT_FALSE(b.available(0));
  EXPECT_FALSE(b.available(kSecond));  // 0.1 back: still 0.1 owed
  EXPECT_TRUE(b.available(3 * kSecond));
  EXPECT_TRUE(b.available(100 * kSecond));
  b.spend(0.5);  // refilled to the burst, not beyond
  EXPECT_FALSE(b.available(100 * kSecond));
  const double t0 = CpuBudget::threadCpuSeconds();
  volatile double x = 0;
  while (CpuBudget::threadCpuSeconds() - t0 < 0.002) x = x + 1;  // the clock counts this thread
  EXPECT_GE(CpuBudget::threadCpuSeconds() - t0, 0.002);
}

TEST(HostAllowList, LoopbackNamesTheGivenOnesAndThePort) {
  HostAllowList l("127.0.0.1", 8080, {"unit7.local"});
  EXPECT_TRUE(l.allows("127.0.0.1:8080"));
  EXPECT_TRUE(l.allows("localhost:8080"));
  EXPECT_TRUE(l.allows("UNIT7.local:8080"));
  EXPECT_FALSE(l.allows("127.0.0.1:8081"));
  EXPECT_FALSE(l.allows("127.0.0.1"));
  EXPECT_FALSE(l.allows("127.0.0.1:"));
  EXPECT_FALSE(l.allows("rebind.example:8080"));
  EXPECT_FALSE(l.allows("10.0.0.5:8080"));
  EXPECT_EQ(l.describe(), "127.0.0.1:8080, localhost:8080, unit7.local:8080");
  HostAllowList v6("::1", 80, {});
  EXPECT_TRUE(v6.allows("[::1]"));
  EXPECT_TRUE(v6.allows("[::1]:80"));
  EXPECT_TRUE(v6.allows("localhost"));
  EXPECT_FALSE(v6.allows("[::1]x"));
}

TEST(HostAllowList, AWildcardBindTakesAddressLiteralsButNoOtherNames) {
  HostAllowList l("0.0.0.0", 8080, {"unit7"});
  EXPECT_TRUE(l.allows("192.168.1.5:8080"));
  EXPECT_TRUE(l.allows("[fe80::1]:8080"));
  EXPECT_TRUE(l.allows("unit7:8080"));
  EXPECT_FALSE(l.allows("localhost:8080"));
  EXPECT_FALSE(l.allows("192.168.1.5.rebind.example:8080"));
  EXPECT_FALSE(validHostName("a b"));
  EXPECT_FALSE(validHostName(""));
  EXPECT_TRUE(validHostName("unit-7.example.com"));
  EXPECT_TRUE(validHostName("fe80::1"));
}

TEST(HttpService, ClientsAreAddressesAndIpv6Slash64s) {
  EXPECT_EQ(clientKeyOf("127.0.0.9"), "127.0.0.9");
  EXPECT_EQ(clientKeyOf("2001:db8:1:2:aaaa:bbbb:cccc:dddd"), "2001:db8:1:2::/64");
  EXPECT_EQ(clientKeyOf("2001:db8:1:2::1"), clientKeyOf("2001:db8:1:2:ffff::2"));
}

}  // namespace
}  // namespace procam::console
