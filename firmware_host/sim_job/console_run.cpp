#include "firmware_host/sim_job/console_run.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/daemon/output_dir.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/sim_job/job_console.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"

namespace procam::host {
namespace {

console::ServerOptions listenOptions(const cli::HostPort& listen, const std::string& token,
                                     const std::vector<std::string>& host_names) {
  console::ServerOptions sopt;
  sopt.host_names = host_names;
  sopt.host = listen.host;
  sopt.port = listen.port;
  sopt.token = token;
  return sopt;
}

void printServing(const console::ConsoleServer& server, const std::string& token,
                  const char* what) {
  std::printf("procamd: console on http://%s:%d/ (%s)%s\n", server.host().c_str(), server.port(),
              token.empty() ? "read-only: actions need --console-token" : "token set", what);
  std::fflush(stdout);
}

}  // namespace

int runJobWithConsole(const UnitJobOptions& job) {
  const auto sopt = listenOptions(job.console, job.console_token, job.console_host_names);
  // The job loads the unit again and reports a bad file the same way; the console needs its
  // names and plan before the job's first stage.
  auto desc = hw::loadUnitFile(job.unit_file);
  if (!desc) {
    spdlog::error("{}", desc.error());
    return cli::kExitBadInput;
  }
  auto backend = console::JobConsole::create(std::move(*desc));
  if (!backend) {
    spdlog::error("{}", backend.error());
    return cli::kExitBadInput;
  }
  auto server = console::ConsoleServer::start(**backend, sopt);
  if (!server) {
    spdlog::error("--console: {}", server.error());
    return cli::kExitBadInput;
  }
  printServing(**server, job.console_token, " while the job runs");
  UnitJobOptions with = job;
  with.live_console = backend->get();
  const int rc = runUnitJob(with);
  (*backend)->finish(stopRequested()      ? "stopped by a signal"
                     : rc == cli::kExitOk ? "done"
                                          : "failed (exit " + std::to_string(rc) + ")");
  (*server)->stop();
  std::printf("procamd: console stopped\n");
  return rc;
}

int runConsoleUnit(const ConsoleRunOptions& o) {
  const auto sopt = listenOptions(o.listen, o.token, o.host_names);
  auto desc = hw::loadUnitFile(o.unit_file);
  if (!desc) {
    spdlog::error("{}", desc.error());
    return cli::kExitBadInput;
  }
  auto inst = hw::sim::loadInstallationFile(o.installation_file);
  if (!inst) {
    spdlog::error("{}", inst.error());
    return cli::kExitBadInput;
  }
  console::SimUnitConsoleOptions copt;
  copt.pace = std::chrono::microseconds(16667);  // a live unit's frame rate
  if (!o.calibration_file.empty()) {
    auto calib = unit::readUnitCalibration(o.calibration_file);
    if (!calib) {
      spdlog::error("--calib: {}", calib.error());
      return cli::kExitBadInput;
    }
    copt.calibration = std::move(*calib);
  }
  auto out = OutputDir::open(o.out_dir);
  if (!out) {
    spdlog::error("--out: {}", out.error());
    return OutputDir::openFailureCode(o.out_dir);
  }
  // The technician's board, parked out of sight until a calibration asks for it.
  unit::SimChessboard board;
  if (auto r = unit::addSimChessboard(*inst, board, o.out_dir); !r) {
    spdlog::error("calibration board: {}", r.error());
    return cli::kExitFailure;
  }
  copt.board = board;
  unit::SimUnitOptions uopt;
  uopt.seed = o.seed;
  uopt.clock = o.clock;
  uopt.costs = o.costs;
  uopt.clock.cpu_scale = desc->target.cpu_scale;
  uopt.clock.gpu_scale = desc->target.gpu_scale;
  auto sim = unit::SimUnit::create(std::move(*desc), std::move(*inst), uopt);
  if (!sim) {
    spdlog::error("{}", sim.error());
    return cli::kExitBadInput;
  }
  auto unit = console::SimUnitConsole::create(**sim, std::move(copt));
  if (!unit) {
    spdlog::error("{}", unit.error());
    return cli::kExitBadInput;
  }
  auto server = console::ConsoleServer::start(**unit, sopt);
  if (!server) {
    spdlog::error("--console: {}", server.error());
    return cli::kExitBadInput;
  }
  (*unit)->start();
  printServing(**server, o.token, "; SIGINT or SIGTERM stops");
  while (!stopRequested()) ::usleep(100'000);
  (*server)->stop();
  (*unit)->stop();
  std::printf("procamd: stopped\n");
  return cli::kExitOk;
}

}  // namespace procam::host
