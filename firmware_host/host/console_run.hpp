#pragma once
// procamd --simulate --mode console: the diagnostics console (docs/console.md) served by the
// daemon over a simulated unit running the unit's plan in real time, until SIGINT or SIGTERM.
#include <string>

namespace procam::host {

struct ConsoleRunOptions {
  std::string unit_file, installation_file;
  std::string listen = "127.0.0.1:8080";  // HOST:PORT
  std::string token;                      // required off loopback; actions always need it
};

int runConsoleUnit(const ConsoleRunOptions& options);

}  // namespace procam::host
