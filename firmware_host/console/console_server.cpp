#include "firmware_host/console/console_server.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <ctime>

#include "firmware_host/console/assets.hpp"
#include "firmware_host/console/console_json.hpp"
#include "firmware_host/display/display_test_patterns.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam::console {
namespace {

using nlohmann::json;

void sendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& message) {
  sendJson(res, {{"error", message}, {"status", status}}, status);
}

std::string defaultMessage(int status) {
  switch (status) {
    case 400:
      return "bad request";
    case 404:
      return "no such endpoint (GET /api lists them)";
    case 405:
      return "method not allowed here";
    case 413:
      return "request body too large";
    case 414:
      return "request URI too long";
    default:
      return "HTTP " + std::to_string(status);
  }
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

std::string presentedToken(const httplib::Request& req) {
  const std::string auth = req.get_header_value("Authorization");
  constexpr std::string_view kBearer = "Bearer ";
  if (auth.starts_with(kBearer)) return auth.substr(kBearer.size());
  if (req.has_param("token")) return req.get_param_value("token");
  return {};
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

}  // namespace

bool isLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

ConsoleServer::ConsoleServer(ConsoleBackend& backend, ServerOptions options)
    : backend_(backend), options_(std::move(options)), http_(std::make_unique<httplib::Server>()) {}

std::expected<std::unique_ptr<ConsoleServer>, std::string> ConsoleServer::start(
    ConsoleBackend& backend, ServerOptions options) {
  if (options.port < 0 || options.port > 65535)
    return std::unexpected("console: port " + std::to_string(options.port) +
                           ": expected 0 (any free port) to 65535");
  if (!isLoopbackHost(options.host) && options.token.size() < 8)
    return std::unexpected(
        "console: bind address '" + options.host +
        "': off the loopback interface a console token of at least 8 characters is "
        "required (given: " +
        std::to_string(options.token.size()) + " characters)");
  if (options.max_body_bytes == 0 || options.rate_per_s <= 0 || options.burst < 1)
    return std::unexpected(
        "console: limits: expected max_body_bytes > 0, rate_per_s > 0 and burst >= 1");
  std::unique_ptr<ConsoleServer> s(new ConsoleServer(backend, std::move(options)));
  s->routes();
  if (s->options_.port == 0) {
    s->port_ = s->http_->bind_to_any_port(s->options_.host);
    if (s->port_ <= 0)
      return std::unexpected("console: cannot bind '" + s->options_.host + "' on any port");
  } else {
    if (!s->http_->bind_to_port(s->options_.host, s->options_.port))
      return std::unexpected("console: cannot bind " + s->options_.host + ":" +
                             std::to_string(s->options_.port) +
                             " (in use, or not an address here)");
    s->port_ = s->options_.port;
  }
  s->thread_ = std::thread([srv = s.get()] { srv->http_->listen_after_bind(); });
  return s;
}

ConsoleServer::~ConsoleServer() {
  stop();
}

void ConsoleServer::stop() {
  if (http_) http_->stop();
  if (thread_.joinable()) thread_.join();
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

bool ConsoleServer::allowRate(const std::string& client) {
  static sched::MonotonicClock clock;  // the unit's one monotonic clock
  const std::int64_t now = sched::toNanos(clock.now());
  std::lock_guard lock(mu_);
  if (buckets_.size() > 1024 && !buckets_.contains(client)) buckets_.clear();  // bounded memory
  auto [it, fresh] = buckets_.try_emplace(client, RateBucket{options_.burst, now});
  RateBucket& b = it->second;
  if (!fresh) {
    b.tokens = std::min(options_.burst, b.tokens + options_.rate_per_s *
                                                       static_cast<double>(now - b.last_ns) / 1e9);
    b.last_ns = now;
  }
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

void ConsoleServer::routes() {
  auto& h = *http_;
  h.set_payload_max_length(options_.max_body_bytes);
  h.set_read_timeout(5, 0);
  h.set_write_timeout(5, 0);
  h.set_keep_alive_max_count(100);
  h.set_tcp_nodelay(true);  // small JSON answers: without it, delayed ACKs add ~40 ms each

  h.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!allowRate(req.remote_addr)) {
      res.set_header("Retry-After", "1");
      sendError(res, 429,
                "too many requests from " + req.remote_addr + ": the limit is " +
                    std::to_string(static_cast<int>(options_.rate_per_s)) + " a second");
      return httplib::Server::HandlerResponse::Handled;
    }
    // Off loopback every read needs the token too; the page itself carries it (?token=).
    if (!isLoopbackHost(options_.host) && !sameSecret(presentedToken(req), options_.token)) {
      sendError(res, 401, "this console needs its token: 'Authorization: Bearer TOKEN' or ?token=");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  h.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) sendError(res, res.status, defaultMessage(res.status));
  });
  h.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown error";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        sendError(res, 500, "console: internal error: " + what);
      });

  auto serveAsset = [](std::string_view name, httplib::Response& res) {
    const EmbeddedAsset* a = findAsset(name);
    if (!a) return sendError(res, 404, "no asset '" + std::string(name) + "'");
    res.set_content(std::string(a->bytes), std::string(contentTypeFor(name)).c_str());
  };
  h.Get("/", [serveAsset](const httplib::Request&, httplib::Response& res) {
    serveAsset("index.html", res);
  });
  h.Get(R"(/([A-Za-z0-9_-]+\.(?:html|js|css|svg)))",
        [serveAsset](const httplib::Request& req, httplib::Response& res) {
          serveAsset(req.matches[1].str(), res);
        });

  h.Get("/api", [](const httplib::Request&, httplib::Response& res) {
    sendJson(res, {{"endpoints", kEndpoints}});
  });
  h.Get("/api/status", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, statusJson(backend_.status()));
  });
  h.Get("/api/plan", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, planJson(backend_.plan(), backend_.frameRateHz()));
  });
  h.Get("/api/latency", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, latencyJson(backend_.latency()));
  });
  h.Get("/api/tasks", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, tasksJson(backend_.tasks()));
  });
  h.Get("/api/counters", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, countersJson(backend_.counters()));
  });
  h.Get("/api/residuals", [this](const httplib::Request&, httplib::Response& res) {
    sendJson(res, residualsJson(backend_.residuals()));
  });
  h.Get("/api/patterns", [](const httplib::Request&, httplib::Response& res) {
    json names = json::array();
    for (auto n : unit::testPatternNames()) names.push_back(n);
    names.push_back("none");
    sendJson(res, {{"patterns", names}});
  });
  h.Get("/api/actions", [this](const httplib::Request&, httplib::Response& res) {
    json entries = json::array();
    for (const auto& e : actionLog()) entries.push_back(logJson(e));
    sendJson(res, {{"actions", entries}});
  });
  h.Get(
      R"(/api/image/([^/]+)/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
        const std::string kind_name = req.matches[1].str(), index_text = req.matches[2].str();
        const auto kind = parseImageKind(kind_name);
        if (!kind)
          return sendError(res, 400,
                           "image kind '" + kind_name +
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
          return sendError(res, 400,
                           "image " + kind_name + " index '" + index_text + "': expected a " +
                               what + " number 0 to " + std::to_string(int(n) - 1));
        auto png = backend_.image(*kind, static_cast<int>(index));
        if (!png)
          return sendError(res, 404,
                           "no " + kind_name + " image for " + what + " " + index_text + " yet");
        res.set_header("Cache-Control", "no-store");
        res.set_content(std::move(*png), "image/png");
      });

  h.Post("/api/action", [this](const httplib::Request& req, httplib::Response& res) {
    if (options_.token.empty())
      return sendError(res, 403,
                       "actions are disabled: this console has no token (start procamd with "
                       "--console-token)");
    if (!sameSecret(presentedToken(req), options_.token))
      return sendError(res, 401, "actions need the console token: 'Authorization: Bearer TOKEN'");
    json body = json::parse(req.body, nullptr, /*allow_exceptions=*/false);
    if (body.is_discarded() || !body.is_object())
      return sendError(res, 400,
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
    if (std::find(std::begin(kActionNames), std::end(kActionNames), a.name) ==
        std::end(kActionNames))
      return sendError(res, 400,
                       "action field 'action': value '" + a.name +
                           "': expected test_pattern, scan, calibrate, pause or resume");
    if (!printableName(a.who))
      return sendError(res, 400,
                       "action field 'who': expected the name of the person asking "
                       "(1 to 64 printable characters)");
    if (a.name == "test_pattern") {
      const std::size_t projectors = backend_.status().projectors.size();
      const std::string p = field("projector").value_or("");
      const bool digits = !p.empty() && p.size() < 4 && std::all_of(p.begin(), p.end(), isDigit);
      if (!digits || std::stoul(p) >= projectors)
        return sendError(res, 400,
                         "action field 'projector': value '" + p +
                             "': expected a projector number 0 to " +
                             std::to_string(int(projectors) - 1));
      const std::string pattern = field("pattern").value_or("");
      if (pattern != "none" && !unit::parseTestPattern(pattern)) {
        std::string names;
        for (auto n : unit::testPatternNames()) names += std::string(n) + ", ";
        return sendError(
            res, 400,
            "action field 'pattern': value '" + pattern + "': expected one of " + names + "none");
      }
      a.args = {{"projector", p}, {"pattern", pattern}};
    }
    ActionLogEntry entry{utcNow(), backend_.status().frames, a.who, req.remote_addr, a.name, a.args,
                         "ok"};
    auto done = backend_.action(a);
    if (!done) entry.result = "refused: " + done.error();
    log(entry);
    if (!done) return sendError(res, 409, a.name + ": " + done.error());
    sendJson(res, {{"ok", true}, {"logged", logJson(entry)}});
  });
}

}  // namespace procam::console
