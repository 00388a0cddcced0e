#include "firmware_host/host/console_run.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/simulated_console_unit.hpp"
#include "firmware_host/host/signals.hpp"

namespace procam::host {

int runConsoleUnit(const ConsoleRunOptions& o) {
  const auto colon = o.listen.rfind(':');
  char* end = nullptr;
  const long port =
      colon == std::string::npos ? -1 : std::strtol(o.listen.c_str() + colon + 1, &end, 10);
  if (colon == std::string::npos || colon == 0 || *end != '\0' || port < 0 || port > 65535) {
    std::fprintf(stderr, "procamd: --console '%s': expected HOST:PORT, e.g. 127.0.0.1:8080\n",
                 o.listen.c_str());
    return cli::kExitBadInput;
  }
  console::SimUnitOptions uopt;
  uopt.unit_file = o.unit_file;
  uopt.installation_file = o.installation_file;
  uopt.pace = std::chrono::microseconds(16667);  // a live unit's frame rate
  auto unit = console::SimulatedConsoleUnit::create(uopt);
  if (!unit) {
    std::fprintf(stderr, "procamd: %s\n", unit.error().c_str());
    return cli::kExitBadInput;
  }
  console::ServerOptions sopt;
  sopt.host = o.listen.substr(0, colon);
  sopt.port = static_cast<int>(port);
  sopt.token = o.token;
  auto server = console::ConsoleServer::start(**unit, sopt);
  if (!server) {
    std::fprintf(stderr, "procamd: --console: %s\n", server.error().c_str());
    return cli::kExitBadInput;
  }
  (*unit)->start();
  std::printf("procamd: console on http://%s:%d/ (%s); SIGINT or SIGTERM stops\n",
              (*server)->host().c_str(), (*server)->port(),
              o.token.empty() ? "read-only: actions need --console-token" : "token set");
  std::fflush(stdout);
  while (!stopRequested()) ::usleep(100'000);
  (*server)->stop();
  (*unit)->stop();
  std::printf("procamd: stopped\n");
  return cli::kExitOk;
}

}  // namespace procam::host
