#pragma once
// procamd --simulate --mode console: the diagnostics console (docs/console.md) served by the
// daemon over the job's simulated unit (unit::SimUnit, console::SimUnitConsole) running the
// unit's plan in real time, until SIGINT or SIGTERM. The technician's calibration board is in
// the office (its print is written to out_dir), so the console's calibrate action can run.
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/sim_job/unit_job.hpp"

namespace procam::host {

struct ConsoleRunOptions {
  std::string unit_file, installation_file;
  cli::HostPort listen{"127.0.0.1", 8080};  // port 0: any free port
  std::string token;                        // required off loopback; actions always need it
  std::vector<std::string> host_names;      // --console-host: more names for the Host check
  std::string calibration_file;             // optional: lets scan run before any calibrate
  std::filesystem::path out_dir = "out";    // the calibration board's print
  std::uint64_t seed = 1;
  sched::SimulatedClockOptions clock;  // as UnitJobOptions's
  const sched::CostProfile* costs = nullptr;
};

int runConsoleUnit(const ConsoleRunOptions& options);

// procamd --simulate --mode run|all --console HOST:PORT: the job (unit_job.hpp) with the
// diagnostics console served while it runs (console::JobConsole over the job's display stage),
// stopped when the job ends or stops (SIGINT, SIGTERM). job.console is the address,
// job.console_token the token. Returns the job's exit code (2 for a bad unit file or an address
// the console cannot listen on).
int runJobWithConsole(const UnitJobOptions& job);

}  // namespace procam::host
