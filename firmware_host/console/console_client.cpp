#include "firmware_host/console/console_client.hpp"

#include <httplib.h>

#include <cstdio>

namespace procam::console {

std::expected<nlohmann::json, std::string> fetchJson(const Endpoint& at, const std::string& path,
                                                     const std::string& token) {
  httplib::Client client(at.host, at.port);
  client.set_connection_timeout(3, 0);
  client.set_read_timeout(5, 0);
  client.set_tcp_nodelay(true);
  httplib::Headers headers;
  if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
  const std::string where = at.host + ":" + std::to_string(at.port) + path;
  auto res = client.Get(path, headers);
  if (!res) return std::unexpected(where + ": " + httplib::to_string(res.error()));
  nlohmann::json body = nlohmann::json::parse(res->body, nullptr, false);
  if (res->status != 200) {
    const std::string msg = !body.is_discarded() && body.contains("error")
                                ? body["error"].get<std::string>()
                                : res->body.substr(0, 200);
    return std::unexpected(where + ": HTTP " + std::to_string(res->status) + ": " + msg);
  }
  if (body.is_discarded()) return std::unexpected(where + ": the answer is not JSON");
  return body;
}

namespace {

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace

std::string formatStatusText(const nlohmann::json& s, const nlohmann::json& tasks,
                             const nlohmann::json& latency, const nlohmann::json& counters) {
  std::string out;
  const auto& lock = s.at("frame_lock");
  out += "unit " + s.value("unit", "?") + ": mode " + s.value("mode", "?") + ", up " +
         fmt("%.1f", s.value("uptime_s", 0.0)) + " s, " +
         std::to_string(s.value("frames", std::int64_t{0})) + " frames\n";
  if (const std::string p = s.value("progress", ""); !p.empty()) out += "progress: " + p + "\n";
  out += "frame lock: " + lock.value("state", "?") + ", phase error " +
         fmt("%.1f", lock.value("phase_error_us", 0.0)) + " us, period " +
         fmt("%.3f", lock.value("period_us", 0.0)) + " us\n";
  out += "wake latency: min " + fmt("%.1f", latency.value("min_us", 0.0)) + " avg " +
         fmt("%.1f", latency.value("avg_us", 0.0)) + " p99 " +
         fmt("%.0f", latency.value("p99_us", 0.0)) + " max " +
         fmt("%.1f", latency.value("max_us", 0.0)) +
         " us (n=" + std::to_string(latency.value("count", std::uint64_t{0})) + ")\n";
  const auto& samples = counters.at("samples");
  if (!samples.empty()) {
    const auto& c = samples.back();
    out += "counters: overruns " + std::to_string(c.value("overruns", 0)) + ", slips " +
           std::to_string(c.value("slips", 0)) + ", invalidated " +
           std::to_string(c.value("invalidated", 0)) + ", dropped frames " +
           std::to_string(c.value("dropped_frames", 0)) + ", usb errors " +
           std::to_string(c.value("usb_errors", 0)) + "\n";
  }
  out += "task          runs  overruns  slips  mean us   p50 us   p99 us  max us  budget us\n";
  for (const auto& t : tasks.at("tasks")) {
    char line[160];
    std::snprintf(line, sizeof line, "%-12s %5llu %9llu %6llu %8.1f %8.1f %8.1f %7.1f %10.1f%s\n",
                  t.value("name", "?").c_str(),
                  static_cast<unsigned long long>(t.value("runs", 0ull)),
                  static_cast<unsigned long long>(t.value("overruns", 0ull)),
                  static_cast<unsigned long long>(t.value("slips", 0ull)), t.value("mean_us", 0.0),
                  t.value("p50_us", 0.0), t.value("p99_us", 0.0), t.value("max_us", 0.0),
                  t.value("budget_us", 0.0),
                  t.value("max_us", 0.0) > t.value("budget_us", 0.0) ? "  OVER BUDGET" : "");
    out += line;
  }
  for (const auto& b : s.at("backends"))
    out += "backend: " + b.value("device", "?") + " -> " + b.value("backend", "?") + "\n";
  const auto& errors = s.at("errors");
  if (errors.empty()) out += "errors: none\n";
  for (const auto& e : errors) out += "error: " + e.get<std::string>() + "\n";
  return out;
}

}  // namespace procam::console
