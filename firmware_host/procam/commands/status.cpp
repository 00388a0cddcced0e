// procam status --connect HOST:PORT: the diagnostics console of a running procamd, in a terminal
// (the same JSON API the console page reads; docs/console.md).
#include <cstdio>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/console/console_client.hpp"

namespace {

int runStatus(int argc, char** argv) {
  procam::cli::ArgParser args(
      argv[0],
      "Prints the status of a running procamd from its diagnostics console: mode, uptime, frame\n"
      "lock, wake latency, counters, tasks against their budgets, backends and errors.\n"
      "Exit 0: printed; 1: the unit could not be reached or answered an error; 2: bad arguments.");
  procam::cli::HostPort connect;
  std::string token;
  args.option("--connect", "HOST:PORT", "the console's address (procamd --console)", connect,
              procam::cli::hostPort(procam::cli::PortZero::kRefused, "127.0.0.1:8080"),
              procam::cli::required());
  args.option("--token", "TOKEN", "the console token, when the console was started with one",
              token);
  if (auto rc = args.parse(argc, argv)) return *rc;

  const procam::console::Endpoint at{connect.host, connect.port};
  nlohmann::json docs[4];
  const char* paths[4] = {"/api/status", "/api/tasks", "/api/latency", "/api/counters"};
  for (int i = 0; i < 4; ++i) {
    auto doc = procam::console::fetchJson(at, paths[i], token);
    if (!doc) {
      procam::cli::printError(args.program(), doc.error());
      return procam::cli::kExitFailure;
    }
    docs[i] = std::move(*doc);
  }
  try {
    std::fputs(procam::console::formatStatusText(docs[0], docs[1], docs[2], docs[3]).c_str(),
               stdout);
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "%s: %s: unexpected answer: %s\n", args.program().c_str(),
                 connect.text().c_str(), e.what());
    return procam::cli::kExitFailure;
  }
  return procam::cli::kExitOk;
}

}  // namespace

PROCAM_COMMAND("status", "status of a running procamd, from its diagnostics console", runStatus);
