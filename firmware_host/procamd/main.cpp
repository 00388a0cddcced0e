// procamd: the unit daemon. Loads a unit description, builds and validates its slot plan and
// runs the unit. With --simulate it runs in the simulated office (hw/installations/; by default
// the one the unit file names) on the lockstep simulated clock, through the same driver code as on
// hardware: calibrate, scan, then display to the walking viewer while scanning (docs/procamd.md).
// --mode timing runs the executive alone, for the timing figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/daemon/daemon_run.hpp"
#include "firmware_host/daemon/hardware_run.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/sim_job/console_run.hpp"
#include "firmware_host/sim_job/unit_job.hpp"
#include "hw/unit_description.hpp"

namespace {

bool parseCount(const std::string& option, const std::string& text, std::uint64_t& out) {
  char* end = nullptr;
  out = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || text[0] == '-') {
    std::fprintf(stderr, "procamd: %s '%s': expected a whole number\n", option.c_str(),
                 text.c_str());
    return false;
  }
  return true;
}

// --installation as the user typed it (relative to the working directory), else the office the
// unit file names, which the unit reader has already resolved against the unit file's folder.
std::optional<std::string> installationFile(const procam::cli::ArgParser& args) {
  if (args.has("--installation")) return *args.get("--installation");
  const std::string unit_file = *args.get("--unit");
  auto unit = procam::hw::loadUnitFile(unit_file);
  if (!unit) {
    std::fprintf(stderr, "procamd: %s\n", unit.error().c_str());
    return std::nullopt;
  }
  if (unit->simulation.installation.empty()) {
    std::fprintf(stderr,
                 "procamd: %s: key 'simulation.installation': missing: expected the simulated "
                 "office the unit runs in (or --installation FILE)\n",
                 unit_file.c_str());
    return std::nullopt;
  }
  return unit->simulation.installation;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace procam;
  cli::ArgParser args(
      "procamd",
      "The projector-camera unit daemon. With --simulate it runs the unit in the simulated\n"
      "office through the real driver code on the simulated clock: --mode all calibrates\n"
      "(a chessboard at poses in the room), scans and builds the surface model, then displays a\n"
      "test card to the walking viewer while scanning hidden in the display; the board moves half\n"
      "way and a projector is knocked by a degree. Writes report.md with pictures, the "
      "calibration\n"
      "and the model into --out. --mode timing runs the executive alone for --duration;\n"
      "--mode console serves the diagnostics console (docs/console.md) over a live simulated "
      "unit.\n"
      "Without --simulate it opens the unit file's real devices (docs/procamd.md, \"Hardware\n"
      "mode\"): --mode calibrate asks a technician on stderr to hold --board at --views views\n"
      "per projector (Enter on stdin when it is held) and writes calib.yml; --mode scan with\n"
      "--calib builds the surface model (model.ply, depth PNGs), without it writes decoded code\n"
      "maps; --mode run with --calib scans, then displays --content for the unit file's viewer\n"
      "on the model while scanning hidden in the display (without --calib: a test card);\n"
      "--mode timing runs the devices for --duration.\n"
      "SIGINT/SIGTERM stop cleanly (the report is still written); SIGHUP reloads the unit file.");
  args.option("--unit", "FILE", "unit description (YAML, see docs/unit_description.md)", true)
      .flag("--simulate", "run in the simulated office on the simulated clock (no hardware)")
      .option("--installation", "FILE",
              "simulation: the office (YAML, docs/simulated_office.md); default the unit file's "
              "simulation.installation")
      .option("--mode", "MODE",
              "all | calibrate | scan | run | timing | console (hardware: calibrate, scan, run, "
              "timing)",
              false, "all")
      .option("--calib", "FILE",
              "scan, run and console modes: the calibration (from --mode calibrate)")
      .option("--out", "DIR", "output folder (report.md, calibration.yml, model.ply, PNGs)", false,
              "out")
      .option("--frames", "N", "run stage: frames displayed to the walking viewer", false, "600")
      .option("--render-every", "N",
              "run stage: full GPU render at least every N frames (and when the viewer moved "
              "100 mm or the display changed), CPU packing of every frame between",
              false, "60")
      .option("--duration", "DURATION", "--mode timing: how long to run (simulated time)", false,
              "10s")
      .option("--latency-histogram", "FILE",
              "--mode timing: inject wake latency drawn from a cyclictest histogram file")
      .option("--seed", "N", "simulation: seed for injected randomness", false, "1")
      .option("--console", "HOST:PORT",
              "where to serve the diagnostics console: always in --mode console; in --mode run "
              "and all while the job runs, when given",
              false, "127.0.0.1:8080")
      .option("--console-token", "TOKEN",
              "--mode console, run, all: token for actions (and for any access off loopback)")
      .option("--board", "SPEC",
              "hardware --mode calibrate: the printed chessboard, chess:COLSxROWS:MM (inner "
              "corners, square size), e.g. chess:9x6:70")
      .option("--views", "N", "hardware --mode calibrate: board views per projector (3 to 9)",
              false, "5")
      .option("--content", "FILE",
              "hardware --mode run with --calib: an image (.png, .jpg) on a desktop 2 m before "
              "the viewer, or a scene (.obj, .ply, .gltf, .glb, world mm); default the test card")
      .option("--look-at", "X,Y,Z",
              "hardware --mode run with --calib: where the viewer looks (world mm); default the "
              "model's centre")
      .option("--tracker", "ADDRESS:PORT",
              "hardware --mode run, tracked viewer (viewer.tracked): the UDP tracker input", false,
              "0.0.0.0:7800")
      .option("--trigger-control", "ID",
              "hardware: the cameras' V4L2 vendor control id for external trigger (0x...)", false,
              "0");
  if (auto rc = args.parse(argc, argv)) return *rc;
  // The log the jobs below write to (docs/ARCHITECTURE.md, "Logging"); the option messages
  // above and below stay the parser's own stderr lines.
  if (auto logged = logging::setupLogging("procamd"); !logged) {
    spdlog::error("{}", logged.error());
    return cli::kExitBadInput;
  }

  std::uint64_t seed = 0;
  if (!parseCount("--seed", *args.get("--seed"), seed)) return cli::kExitBadInput;
  const std::string mode = *args.get("--mode");
  host::installDaemonSignalHandlers();
  // A line that rewrites itself on a terminal, stage lines in a pipe or the journal.
  const bool progress = true;

  if (mode == "console" && args.has("--simulate")) {
    host::ConsoleRunOptions copt;
    copt.unit_file = *args.get("--unit");
    const auto installation = installationFile(args);
    if (!installation) return cli::kExitBadInput;
    copt.installation_file = *installation;
    copt.listen = *args.get("--console");
    copt.token = args.getOr("--console-token", "");
    copt.calibration_file = args.getOr("--calib", "");
    copt.out_dir = *args.get("--out");
    copt.seed = seed;
    return host::runConsoleUnit(copt);
  }
  // Without --simulate: the unit's real devices (docs/procamd.md, "Hardware mode").
  if (!args.has("--simulate")) {
    host::HardwareRunOptions hopt;
    hopt.unit_file = *args.get("--unit");
    hopt.mode = mode;
    auto duration = cli::parseDuration("--duration", *args.get("--duration"));
    if (!duration) {
      std::fprintf(stderr, "procamd: %s\n", duration.error().c_str());
      return cli::kExitBadInput;
    }
    hopt.duration = *duration;
    hopt.out_dir = *args.get("--out");
    std::uint64_t frames = 0;
    if (!parseCount("--frames", *args.get("--frames"), frames)) return cli::kExitBadInput;
    hopt.frames = static_cast<std::int64_t>(std::max<std::uint64_t>(frames, 1));
    const std::string control = *args.get("--trigger-control");
    char* end = nullptr;
    const unsigned long id = std::strtoul(control.c_str(), &end, 0);
    if (control.empty() || *end != '\0' || control[0] == '-' || id > 0xffffffffUL) {
      std::fprintf(stderr, "procamd: --trigger-control '%s': expected a V4L2 control id (0x...)\n",
                   control.c_str());
      return cli::kExitBadInput;
    }
    hopt.trigger_control = static_cast<std::uint32_t>(id);
    hopt.progress = progress;
    hopt.board = args.getOr("--board", "");
    std::uint64_t views = 0;
    if (!parseCount("--views", *args.get("--views"), views)) return cli::kExitBadInput;
    if (views < 3 || views > 9) {
      std::fprintf(stderr, "procamd: --views %llu: expected 3 to 9 board views per projector\n",
                   static_cast<unsigned long long>(views));
      return cli::kExitBadInput;
    }
    hopt.views = static_cast<int>(views);
    hopt.calibration_file = args.getOr("--calib", "");
    hopt.content = args.getOr("--content", "");
    if (args.has("--look-at")) {
      const std::string text = *args.get("--look-at");
      double v[3] = {0, 0, 0};
      char tail = 0;
      if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3 ||
          !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        std::fprintf(stderr, "procamd: --look-at '%s': expected X,Y,Z (three numbers in mm)\n",
                     text.c_str());
        return cli::kExitBadInput;
      }
      hopt.look_at_mm = cv::Vec3d(v[0], v[1], v[2]);
    }
    hopt.tracker_listen = *args.get("--tracker");
    std::uint64_t every = 0;
    if (!parseCount("--render-every", *args.get("--render-every"), every))
      return cli::kExitBadInput;
    if (every < 1 || every > 600) {
      std::fprintf(stderr, "procamd: --render-every %llu: expected 1 to 600\n",
                   static_cast<unsigned long long>(every));
      return cli::kExitBadInput;
    }
    hopt.render_every = static_cast<std::int64_t>(every);
    return host::runHardware(hopt);
  }
  if (mode == "timing") {
    host::DaemonOptions opts;
    opts.unit_file = *args.get("--unit");
    auto duration = cli::parseDuration("--duration", *args.get("--duration"));
    if (!duration) {
      std::fprintf(stderr, "procamd: %s\n", duration.error().c_str());
      return cli::kExitBadInput;
    }
    opts.duration = *duration;
    opts.latency_histogram = args.getOr("--latency-histogram", "");
    opts.seed = seed;
    opts.progress = progress;
    return host::runDaemon(opts);
  }

  host::UnitJobOptions job;
  if (mode == "all")
    job.mode = host::JobMode::All;
  else if (mode == "calibrate")
    job.mode = host::JobMode::Calibrate;
  else if (mode == "scan")
    job.mode = host::JobMode::Scan;
  else if (mode == "run")
    job.mode = host::JobMode::Run;
  else {
    std::fprintf(stderr,
                 "procamd: --mode '%s': expected all, calibrate, scan, run, timing or console\n",
                 mode.c_str());
    return cli::kExitBadInput;
  }
  std::uint64_t frames = 0;
  if (!parseCount("--frames", *args.get("--frames"), frames)) return cli::kExitBadInput;
  if (frames < 60 || frames > 100000) {
    std::fprintf(stderr, "procamd: --frames %llu: expected 60 to 100000\n",
                 static_cast<unsigned long long>(frames));
    return cli::kExitBadInput;
  }
  job.unit_file = *args.get("--unit");
  const auto installation = installationFile(args);
  if (!installation) return cli::kExitBadInput;
  job.installation_file = *installation;
  job.calibration_file = args.getOr("--calib", "");
  job.out_dir = *args.get("--out");
  job.run_frames = static_cast<std::int64_t>(frames);
  std::uint64_t render_every = 0;
  if (!parseCount("--render-every", *args.get("--render-every"), render_every))
    return cli::kExitBadInput;
  if (render_every < 1 || render_every > 600) {
    std::fprintf(stderr, "procamd: --render-every %llu: expected 1 to 600\n",
                 static_cast<unsigned long long>(render_every));
    return cli::kExitBadInput;
  }
  job.render_every = static_cast<std::int64_t>(render_every);
  job.seed = seed;
  job.progress = progress;
  if (args.has("--console") || args.has("--console-token")) {
    if (job.mode != host::JobMode::Run && job.mode != host::JobMode::All) {
      std::fprintf(stderr,
                   "procamd: --console with --mode %s: the console is served in --mode console, "
                   "run and all\n",
                   mode.c_str());
      return cli::kExitBadInput;
    }
    job.console = *args.get("--console");
    job.console_token = args.getOr("--console-token", "");
    return host::runJobWithConsole(job);
  }
  return host::runUnitJob(job);
}
