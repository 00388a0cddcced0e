#include "firmware_host/host/console_run.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/sim_unit_console.hpp"
#include "firmware_host/host/output_dir.hpp"
#include "firmware_host/host/signals.hpp"
#include "firmware_host/unit/sim_calibration_board.hpp"
#include "firmware_host/unit/unit_calibration_io.hpp"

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
  auto desc = hw::loadUnitFile(o.unit_file);
  if (!desc) {
    std::fprintf(stderr, "procamd: %s\n", desc.error().c_str());
    return cli::kExitBadInput;
  }
  auto inst = hw::sim::loadInstallationFile(o.installation_file);
  if (!inst) {
    std::fprintf(stderr, "procamd: %s\n", inst.error().c_str());
    return cli::kExitBadInput;
  }
  console::SimUnitConsoleOptions copt;
  copt.pace = std::chrono::microseconds(16667);  // a live unit's frame rate
  if (!o.calibration_file.empty()) {
    auto calib = unit::readUnitCalibration(o.calibration_file);
    if (!calib) {
      std::fprintf(stderr, "procamd: --calib: %s\n", calib.error().c_str());
      return cli::kExitBadInput;
    }
    copt.calibration = std::move(*calib);
  }
  auto out = OutputDir::open(o.out_dir);
  if (!out) {
    std::fprintf(stderr, "procamd: --out: %s\n", out.error().c_str());
    return cli::kExitBadInput;
  }
  // The technician's board, parked out of sight until a calibration asks for it.
  unit::SimChessboard board;
  if (auto r = unit::addSimChessboard(*inst, board, o.out_dir); !r) {
    std::fprintf(stderr, "procamd: calibration board: %s\n", r.error().c_str());
    return cli::kExitFailure;
  }
  copt.board = board;
  unit::SimUnitOptions uopt;
  uopt.seed = o.seed;
  auto sim = unit::SimUnit::create(std::move(*desc), std::move(*inst), uopt);
  if (!sim) {
    std::fprintf(stderr, "procamd: %s\n", sim.error().c_str());
    return cli::kExitBadInput;
  }
  auto unit = console::SimUnitConsole::create(**sim, std::move(copt));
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
