#pragma once
// The terminal side of the console: `procam status --connect HOST:PORT` fetches the JSON API of
// a running procamd and prints what a technician checks first.
#include <expected>
#include <string>

#include <nlohmann/json.hpp>

namespace procam::console {

struct Endpoint {
  std::string host;
  int port = 0;
};
// "HOST:PORT" (IPv4 or a name; [v6]:PORT) -> endpoint; the error names the value and the form.
std::expected<Endpoint, std::string> parseEndpoint(const std::string& text);

// GET path, parsed as JSON; errors name the address, the path and the HTTP status or failure.
std::expected<nlohmann::json, std::string> fetchJson(const Endpoint& at, const std::string& path,
                                                     const std::string& token);

// The status screen from the documents of /api/status, /api/tasks, /api/latency, /api/counters.
std::string formatStatusText(const nlohmann::json& status, const nlohmann::json& tasks,
                             const nlohmann::json& latency, const nlohmann::json& counters);

}  // namespace procam::console
