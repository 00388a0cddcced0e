#include "firmware_host/console/console_server.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <functional>
#include <optional>
#include <regex>

#include <nlohmann/json.hpp>

#include "firmware_host/console/assets.hpp"
#include "firmware_host/console/console_json.hpp"
#include "firmware_host/console/host_allow_list.hpp"
#include "firmware_host/display/display_test_patterns.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam::console {
namespace {

using nlohmann::json;

// Messages quote what the request said (a URL-decoded path piece may be any bytes): bytes that
// are not UTF-8 are sent as U+FFFD, where the strict dump would throw and turn a client's 400
// into a 500.
HttpResponse jsonAnswer(const json& body, int status = 200) {
  HttpResponse r;
  r.status = status;
  r.content_type = "application/json";
  r.headers = {{"Cache-Control", "no-store"}, {"X-Content-Type-Options", "nosniff"}};
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

HttpResponse errorAnswer(int status, const std::string& message) {
  return jsonAnswer({{"error", message}, {"status", status}}, status);
}

// Compares without an early exit, so response times say nothing about how much of a guess was
// right.
bool sameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  return diff == 0;
}

std::string bearerToken(const HttpRequest& req) {
  const std::string auth = req.header("authorization");
  constexpr std::string_view kBearer = "Bearer ";
  return auth.starts_with(kBearer) ? auth.substr(kBearer.size()) : std::string();
}

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

bool printableName(const std::string& s) {
  return !s.empty() && s.size() <= 64 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return c >= 0x20 && c < 0x7f; });
}

// "application/json" with or without parameters ("; charset=utf-8"), any case.
bool isJsonType(std::string type) {
  type = type.substr(0, type.find(';'));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  std::transform(type.begin(), type.end(), type.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return type == "application/json";
}

json logJson(const ActionLogEntry& e) {
  return {{"time_utc", e.time_utc}, {"frame", e.frame}, {"who", e.who},      {"from", e.from},
          {"action", e.action},     {"args", e.args},   {"result", e.result}};
}

const json kEndpoints = json::array({
    {{"method", "GET"}, {"path", "/api"}, {"what", "this list"}},
    {{"method", "GET"},
     {"path", "/api/status"},
     {"what", "mode, uptime, frames, frame lock, backends, errors"}},
    {{"method", "GET"},
     {"path", "/api/plan"},
     {"what", "the slot plan's cycle: roles, triggers, exposures"}},
    {{"method", "GET"},
     {"path", "/api/latency"},
     {"what", "wake-latency histogram with p99 and max"}},
    {{"method", "GET"}, {"path", "/api/tasks"}, {"what", "per-task run time against budget"}},
    {{"method", "GET"}, {"path", "/api/counters"}, {"what", "counters over time"}},
    {{"method", "GET"}, {"path", "/api/residuals"}, {"what", "calibration residuals per view"}},
    {{"method", "GET"}, {"path", "/api/patterns"}, {"what", "test pattern names"}},
    {{"method", "GET"},
     {"path", "/api/image/{kind}/{index}"},
     {"what", "PNG: capture|columns|depth (camera), coverage|blend (projector)"}},
    {{"method", "GET"}, {"path", "/api/actions"}, {"what", "the action log"}},
    {{"method", "POST"},
     {"path", "/api/action"},
     {"what", "test_pattern, scan, calibrate, pause, resume (token)"}},
});

HttpResponse assetAnswer(std::string_view name) {
  const EmbeddedAsset* a = findAsset(name);
  if (!a) return errorAnswer(404, "no asset '" + std::string(name) + "'");
  HttpResponse r;
  r.content_type = std::string(contentTypeFor(name));
  r.headers = {{"X-Content-Type-Options", "nosniff"}};
  r.body = std::string(a->bytes);
  return r;
}

}  // namespace

// The route table: a method, a path pattern and what answers it.
struct ConsoleServer::Routes {
  struct Route {
    std::string method;
    std::regex pattern;
    std::function<HttpResponse(HttpRequest&)> answer;
  };
  std::vector<Route> table;
  std::optional<HostAllowList> hosts;

  void get(const char* pattern, std::function<HttpResponse(HttpRequest&)> f) {
    table.push_back({"GET", std::regex(pattern), std::move(f)});
  }
  HttpResponse dispatch(HttpRequest& req) const {
    // HEAD is GET without the body (HttpService leaves the body out).
    const std::string method = req.method == "HEAD" ? "GET" : req.method;
    bool other_method = false;
    for (const auto& r : table) {
      std::smatch m;
      if (!std::regex_match(req.path, m, r.pattern)) continue;
      if (r.method != method) {
        other_method = true;
        continue;
      }
      req.matches.assign(m.begin(), m.end());
      return r.answer(req);
    }
    return other_method ? errorAnswer(405, "method not allowed here")
                        : errorAnswer(404, "no such endpoint (GET /api lists them)");
  }
};

bool isLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

std::expected<void, std::string> checkToken(const std::string& token) {
  const bool printable =
      std::all_of(token.begin(), token.end(), [](unsigned char c) { return c > 0x20 && c < 0x7f; });
  if (printable && token.size() >= kMinTokenLength) return {};
  return std::unexpected(
      "expected at least " + std::to_string(kMinTokenLength) +
      " printable ASCII characters without spaces (given: " + std::to_string(token.size()) +
      " bytes" + (printable ? "" : ", some of them spaces, control or non-ASCII bytes") + ")");
}

ConsoleServer::ConsoleServer(ConsoleBackend& backend, ServerOptions options)
    : backend_(backend),
      options_(std::move(options)),
      routes_(std::make_unique<Routes>()),
      limiter_(RateLimits{options_.rate_per_s, options_.burst, options_.global_rate_per_s,
                          options_.global_burst, options_.rate_clients}) {}

std::expected<std::unique_ptr<ConsoleServer>, std::string> ConsoleServer::start(
    ConsoleBackend& backend, ServerOptions options) {
  if (options.port < 0 || options.port > 65535)
    return std::unexpected("console: port " + std::to_string(options.port) +
                           ": expected 0 (any free port) to 65535");
  if (!options.token.empty())
    if (auto ok = checkToken(options.token); !ok)
      return std::unexpected("console token: " + ok.error());
  if (!isLoopbackHost(options.host) && options.token.empty())
    return std::unexpected("console: bind address '" + options.host +
                           "': off the loopback interface a console token is required");
  for (const auto& n : options.host_names)
    if (!validHostName(n))
      return std::unexpected("console host name '" + n +
                             "': expected a DNS name (letters, digits, '-', '.') or an address");
  if (options.max_body_bytes == 0 || options.rate_per_s <= 0 || options.burst < 1 ||
      options.global_rate_per_s <= 0 || options.global_burst < 1 || options.rate_clients == 0)
    return std::unexpected(
        "console: limits: expected max_body_bytes > 0, rates > 0, bursts >= 1 and rate_clients "
        "> 0");
  std::unique_ptr<ConsoleServer> s(new ConsoleServer(backend, std::move(options)));
  s->routes();
  const ServerOptions& o = s->options_;
  HttpServiceOptions h;
  h.host = o.host;
  h.port = o.port;
  h.limits.max_body = o.max_body_bytes;
  h.max_connections = o.max_connections;
  h.max_connections_per_client = o.max_connections_per_client;
  h.request_deadline = o.request_deadline;
  h.idle_timeout = o.idle_timeout;
  h.max_requests_per_connection = o.max_requests_per_connection;
  h.worker_threads = o.http_threads;
  h.thread_nice = o.thread_nice;
  h.cpu_share = o.cpu_share;
  h.cpu_burst = o.cpu_burst;
  ConsoleServer* self = s.get();
  auto http = HttpService::start(
      h, [self](HttpRequest& req) { return self->handle(req); }, errorAnswer);
  if (!http) return std::unexpected(http.error());
  s->http_ = std::move(*http);
  s->port_ = s->http_->port();
  s->routes_->hosts.emplace(o.host, s->port_, o.host_names);
  return s;
}

ConsoleServer::~ConsoleServer() {
  stop();
}

void ConsoleServer::stop() {
  if (http_) http_->stop();
}

std::vector<pid_t> ConsoleServer::threadIds() const {
  return http_ ? http_->threadIds() : std::vector<pid_t>{};
}

std::vector<ActionLogEntry> ConsoleServer::actionLog() const {
  std::lock_guard lock(mu_);
  return {log_.begin(), log_.end()};
}

void ConsoleServer::log(ActionLogEntry entry) {
  std::lock_guard lock(mu_);
  log_.push_back(std::move(entry));
  while (log_.size() > options_.action_log) log_.pop_front();
}

HttpResponse ConsoleServer::handle(HttpRequest& req) {
  static sched::MonotonicClock clock;  // the unit's one monotonic clock
  RateLimiter::Verdict verdict;
  {
    std::lock_guard lock(mu_);
    verdict = limiter_.allow(clientKeyOf(req.remote_addr), sched::toNanos(clock.now()));
  }
  if (verdict != RateLimiter::Verdict::kAllowed) {
    const std::string why = verdict == RateLimiter::Verdict::kClientLimited
                                ? "too many requests from " + req.remote_addr + ": the limit is " +
                                      std::to_string(static_cast<int>(options_.rate_per_s)) +
                                      " a second"
                            : verdict == RateLimiter::Verdict::kGlobalLimited
                                ? "too many requests: the console answers " +
                                      std::to_string(static_cast<int>(options_.global_rate_per_s)) +
                                      " a second from all clients together"
                                : "too many requests: too many clients at once";
    HttpResponse r = errorAnswer(429, why);
    r.headers.emplace_back("Retry-After", "1");
    return r;
  }
  const std::string host = req.header("host");
  if (host.empty()) return errorAnswer(400, "bad request: a Host header is required");
  if (!routes_->hosts->allows(host))
    return errorAnswer(421, "Host '" + host + "' is not a name of this console: expected " +
                                routes_->hosts->describe() +
                                " (procamd --console-host NAME adds a name)");
  // Off loopback every read needs the token too; the page itself carries it (?token=).
  if (!isLoopbackHost(options_.host)) {
    const std::string presented =
        req.hasHeader("authorization") ? bearerToken(req) : req.param("token");
    if (!sameSecret(presented, options_.token))
      return errorAnswer(401,
                         "this console needs its token: 'Authorization: Bearer TOKEN' or ?token=");
  }
  return routes_->dispatch(req);
}

HttpResponse ConsoleServer::action(const HttpRequest& req) {
  if (options_.token.empty())
    return errorAnswer(403,
                       "actions are disabled: this console has no token (start procamd with "
                       "--console-token)");
  // Only a header a page can set through fetch() with a CORS preflight (which the console never
  // grants): a cross-site form or a link cannot act. A token in the address ends up in histories
  // and logs, so actions refuse it even when the header is right.
  if (req.hasParam("token"))
    return errorAnswer(401,
                       "actions take the token only in the header 'Authorization: Bearer TOKEN', "
                       "not in the address (?token=)");
  if (!sameSecret(bearerToken(req), options_.token))
    return errorAnswer(401, "actions need the console token: 'Authorization: Bearer TOKEN'");
  if (!isJsonType(req.header("content-type")))
    return errorAnswer(415, "action body: expected Content-Type application/json (given: '" +
                                req.header("content-type") + "')");
  json body = json::parse(req.body, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded() || !body.is_object())
    return errorAnswer(400,
                       "action body: expected a JSON object like "
                       "{\"action\":\"pause\",\"who\":\"NAME\"}");
  auto field = [&](const char* key) -> std::optional<std::string> {
    if (!body.contains(key)) return std::nullopt;
    const json& v = body[key];
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_integer()) return std::to_string(v.get<long long>());
    return std::string("\x01");  // a value of the wrong type, refused below
  };
  ActionRequest a;
  a.name = field("action").value_or("");
  a.who = field("who").value_or("");
  if (std::find(std::begin(kActionNames), std::end(kActionNames), a.name) == std::end(kActionNames))
    return errorAnswer(400, "action field 'action': value '" + a.name +
                                "': expected test_pattern, scan, calibrate, pause or resume");
  if (!printableName(a.who))
    return errorAnswer(400,
                       "action field 'who': expected the name of the person asking "
                       "(1 to 64 printable characters)");
  if (a.name == "test_pattern") {
    const std::size_t projectors = backend_.status().projectors.size();
    const std::string p = field("projector").value_or("");
    const bool digits = !p.empty() && p.size() < 4 && std::all_of(p.begin(), p.end(), isDigit);
    if (!digits || std::stoul(p) >= projectors)
      return errorAnswer(400, "action field 'projector': value '" + p +
                                  "': expected a projector number 0 to " +
                                  std::to_string(int(projectors) - 1));
    const std::string pattern = field("pattern").value_or("");
    if (pattern != "none" && !unit::parseTestPattern(pattern)) {
      std::string names;
      for (auto n : unit::testPatternNames()) names += std::string(n) + ", ";
      return errorAnswer(400, "action field 'pattern': value '" + pattern + "': expected one of " +
                                  names + "none");
    }
    a.args = {{"projector", p}, {"pattern", pattern}};
  }
  ActionLogEntry entry{utcNow(), backend_.status().frames, a.who, req.remote_addr, a.name, a.args,
                       "ok"};
  auto done = backend_.action(a);
  if (!done) entry.result = "refused: " + done.error();
  log(entry);
  if (!done) return errorAnswer(409, a.name + ": " + done.error());
  return jsonAnswer({{"ok", true}, {"logged", logJson(entry)}});
}

void ConsoleServer::routes() {
  Routes& r = *routes_;
  r.get("/", [](HttpRequest&) { return assetAnswer("index.html"); });
  r.get(R"(/([A-Za-z0-9_-]+\.(?:html|js|css|svg)))",
        [](HttpRequest& req) { return assetAnswer(req.matches[1]); });
  r.get("/api", [](HttpRequest&) { return jsonAnswer({{"endpoints", kEndpoints}}); });
  r.get("/api/status", [this](HttpRequest&) { return jsonAnswer(statusJson(backend_.status())); });
  r.get("/api/plan", [this](HttpRequest&) {
    return jsonAnswer(planJson(backend_.plan(), backend_.frameRateHz()));
  });
  r.get("/api/latency",
        [this](HttpRequest&) { return jsonAnswer(latencyJson(backend_.latency())); });
  r.get("/api/tasks", [this](HttpRequest&) { return jsonAnswer(tasksJson(backend_.tasks())); });
  r.get("/api/counters",
        [this](HttpRequest&) { return jsonAnswer(countersJson(backend_.counters())); });
  r.get("/api/residuals",
        [this](HttpRequest&) { return jsonAnswer(residualsJson(backend_.residuals())); });
  r.get("/api/patterns", [](HttpRequest&) {
    json names = json::array();
    for (auto n : unit::testPatternNames()) names.push_back(n);
    names.push_back("none");
    return jsonAnswer({{"patterns", names}});
  });
  r.get("/api/actions", [this](HttpRequest&) {
    json entries = json::array();
    for (const auto& e : actionLog()) entries.push_back(logJson(e));
    return jsonAnswer({{"actions", entries}});
  });
  r.get(R"(/api/image/([^/]+)/([^/]+))", [this](HttpRequest& req) {
    const std::string kind_name = req.matches[1], index_text = req.matches[2];
    const auto kind = parseImageKind(kind_name);
    if (!kind)
      return errorAnswer(400, "image kind '" + kind_name +
                                  "': expected capture, columns, depth, coverage, blend or view");
    const ConsoleStatus st = backend_.status();
    const bool viewer = *kind == ImageKind::View;
    const std::size_t n = viewer                        ? 1
                          : imageIndexedByCamera(*kind) ? st.cameras.size()
                                                        : st.projectors.size();
    const char* what = viewer ? "viewer" : imageIndexedByCamera(*kind) ? "camera" : "projector";
    const bool digits = !index_text.empty() && index_text.size() < 6 &&
                        std::all_of(index_text.begin(), index_text.end(), isDigit);
    const std::size_t index = digits ? std::stoul(index_text) : n;
    if (index >= n)
      return errorAnswer(400, "image " + kind_name + " index '" + index_text + "': expected a " +
                                  what + " number 0 to " + std::to_string(int(n) - 1));
    auto png = backend_.image(*kind, static_cast<int>(index));
    if (!png)
      return errorAnswer(404, "no " + kind_name + " image for " + what + " " + index_text + " yet");
    HttpResponse res;
    res.content_type = "image/png";
    res.headers = {{"Cache-Control", "no-store"}, {"X-Content-Type-Options", "nosniff"}};
    res.body = std::move(*png);
    return res;
  });
  // POST /api/action is answered by action(); listed so a GET of it is a 405, not a 404.
  r.table.push_back(
      {"POST", std::regex("/api/action"), [this](HttpRequest& req) { return action(req); }});
}

}  // namespace procam::console
