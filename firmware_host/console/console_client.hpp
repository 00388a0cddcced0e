#pragma once
// The terminal side of the console: `procam status --connect HOST:PORT` fetches the JSON API of
// a running procamd and prints what a technician checks first.
#include <expected>
#include <string>

#include <nlohmann/json.hpp>

namespace procam::console {

// Where a console listens; the programs read it from HOST:PORT with cli::parseHostPort.
struct Endpoint {
  std::string host;  // a name, an IPv4 address, or an IPv6 address without brackets
  int port = 0;
};

// GET path, parsed as JSON; errors name the address, the path and the HTTP status or failure.
std::expected<nlohmann::json, std::string> fetchJson(const Endpoint& at, const std::string& path,
                                                     const std::string& token);

// The status screen from the documents of /api/status, /api/tasks, /api/latency, /api/counters.
std::string formatStatusText(const nlohmann::json& status, const nlohmann::json& tasks,
                             const nlohmann::json& latency, const nlohmann::json& counters);

}  // namespace procam::console
