// procamd: the unit daemon. Loads a unit description, builds and validates its slot plan and
// runs the unit. With --simulate it runs in the simulated office (hw/installations/; by default
// the one the unit file names) on the lockstep simulated clock, through the same driver code as on
// hardware: calibrate, scan, then display to the walking viewer while scanning (docs/procamd.md).
// --mode timing runs the executive alone, for the timing figures.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <expected>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/choices.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/cli/guarded_main.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/host_allow_list.hpp"
#include "firmware_host/daemon/daemon_run.hpp"
#include "firmware_host/daemon/hardware_run.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/sim_job/console_run.hpp"
#include "firmware_host/sim_job/unit_job.hpp"
#include "hw/unit_description.hpp"
#include "sched/cost_profile.hpp"
#include "sched/realtime.hpp"

namespace {

// --installation as the user typed it (relative to the working directory), else the office the
// unit file names, which the unit reader has already resolved against the unit file's folder.
std::optional<std::string> installationFile(const std::optional<std::string>& given,
                                            const std::string& unit_file) {
  if (given) return *given;
  auto unit = procam::hw::loadUnitFile(unit_file);
  if (!unit) {
    procam::cli::printError("procamd", unit.error());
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

// The files a mode writes into --out whatever happens (a console's actions write only on request,
// a run's calib_recovered.yml when a projector moved: it is counted, since it would replace a
// --calib of that name).
std::vector<std::string> filesWritten(const std::string& mode, bool simulate) {
  std::vector<std::string> names;
  if (mode == "console") return names;
  if (mode != "timing") names.push_back("report.md");
  if (mode == "all" || mode == "calibrate")
    names.push_back(simulate ? "calibration.yml" : "calib.yml");
  if (mode == "all" || mode == "scan" || mode == "run") names.push_back("model.ply");
  if (mode == "run") names.push_back("calib_recovered.yml");
  return names;
}

int run(int argc, char** argv) {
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
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  std::string unit_file, mode, calib, out, histogram, console_token, board, content;
  std::string costs_file, record_costs;
  std::optional<std::string> installation;
  std::vector<std::string> console_hosts;
  std::optional<std::array<double, 3>> look_at;
  bool simulate = false;
  std::uint64_t frames = 0, seed = 0;
  std::int64_t render_every = 0;
  int views = 0;
  sched::Nanos duration{};
  // The simulated clock's cost rule, or the host's own clock (monotonic).
  enum class ClockChoice { Charged, Free, Modelled, Monotonic };
  ClockChoice clock_choice = ClockChoice::Charged;
  cli::HostPort console, tracker;
  std::uint32_t trigger_control = 0;
  args.option("--unit", "FILE", "unit description (YAML, see docs/unit_description.md)", unit_file,
              cli::required())
      .flag("--simulate", "run in the simulated office on the simulated clock (no hardware)",
            simulate)
      .option("--installation", "FILE",
              "simulation: the office (YAML, docs/simulated_office.md); default the unit file's "
              "simulation.installation",
              installation)
      .option("--mode", "MODE",
              "all | calibrate | scan | run | timing | console (hardware: calibrate, scan, run, "
              "timing)",
              mode, cli::oneOf({"all", "calibrate", "scan", "run", "timing", "console"}),
              cli::byDefault("all"))
      .option("--calib", "FILE",
              "scan, run and console modes: the calibration (from --mode calibrate)", calib)
      .option("--out", "DIR", "output folder (report.md, calibration.yml, model.ply, PNGs)", out,
              cli::byDefault("out"))
      .option("--frames", "N", "run stage: frames displayed to the walking viewer", frames,
              cli::whole<std::uint64_t>(0, kMax, "a whole number"), cli::byDefault("600"))
      .option("--render-every", "N",
              "run stage: full GPU render at least every N frames (and when the viewer moved "
              "100 mm or the display changed), CPU packing of every frame between",
              render_every, cli::whole<std::int64_t>(1, 600, "1 to 600"), cli::byDefault("60"))
      .option("--duration", "DURATION", "--mode timing: how long to run (simulated time)", duration,
              cli::parseDuration, cli::byDefault("10s"))
      .option("--clock", "COST",
              "--simulate: charged (work costs the CPU time it takes: whether the unit keeps "
              "its frame), free (work costs nothing: the same trace every run), modelled "
              "(each task run costs what --costs FILE draws for it: realistic and the same from "
              "the same seed) or monotonic (--mode timing: the executive paced by this machine's "
              "clock in real time, the real-time thread SCHED_FIFO where permitted); "
              "default charged",
              clock_choice,
              cli::oneOf<ClockChoice>({{"charged", ClockChoice::Charged},
                                       {"free", ClockChoice::Free},
                                       {"modelled", ClockChoice::Modelled},
                                       {"monotonic", ClockChoice::Monotonic}}))
      .option("--costs", "FILE",
              "--clock modelled: what each task costs, as --record-costs wrote it", costs_file)
      .option("--record-costs", "FILE",
              "--simulate: when the run ends, write what each task cost (run-time percentiles of "
              "the display stage, or of --mode timing's run) for --clock modelled",
              record_costs)
      .option("--latency-histogram", "FILE",
              "--mode timing: inject wake latency drawn from a cyclictest histogram file",
              histogram)
      .option("--seed", "N", "simulation: seed for injected randomness", seed,
              cli::whole<std::uint64_t>(0, kMax, "a whole number"), cli::byDefault("1"))
      .option("--console", "HOST:PORT",
              "where to serve the diagnostics console: always in --mode console; in --mode run "
              "and all while the job runs, when given",
              console, cli::hostPort(cli::PortZero::kAnyFree, "127.0.0.1:8080"),
              cli::byDefault("127.0.0.1:8080"))
      .option("--console-token", "TOKEN",
              "--mode console, run, all: token for actions (and for any access off loopback), at "
              "least 16 printable ASCII characters without spaces",
              console_token,
              [](const std::string& opt,
                 const std::string& text) -> std::expected<std::string, std::string> {
                // The message leaves the token out: it is a secret, and may be on a screen.
                if (auto ok = console::checkToken(text); !ok)
                  return std::unexpected(opt + ": " + ok.error());
                return text;
              })
      .option("--console-host", "NAME[,NAME]",
              "--mode console, run, all: names the console is reached by besides its address "
              "(the Host header; others are refused, against DNS rebinding)",
              console_hosts,
              [](const std::string& opt,
                 const std::string& text) -> std::expected<std::vector<std::string>, std::string> {
                std::vector<std::string> names;
                std::size_t from = 0;
                for (;;) {
                  const std::size_t comma = std::min(text.find(',', from), text.size());
                  names.push_back(text.substr(from, comma - from));
                  if (!console::validHostName(names.back()))
                    return std::unexpected(opt + " '" + text +
                                           "': expected host names (letters, digits, '-', '.') "
                                           "or addresses, separated by commas");
                  if (comma == text.size()) return names;
                  from = comma + 1;
                }
              })
      .option("--board", "SPEC",
              "hardware --mode calibrate: the printed chessboard, chess:COLSxROWS:MM (inner "
              "corners, square size), e.g. chess:9x6:70",
              board)
      .option("--views", "N", "hardware --mode calibrate: board views per projector (3 to 9)",
              views, cli::whole(3, 9, "3 to 9 board views per projector"), cli::byDefault("5"))
      .option("--content", "FILE",
              "hardware --mode run with --calib: an image (.png, .jpg) on a desktop 2 m before "
              "the viewer, or a scene (.obj, .ply, .gltf, .glb, world mm); default the test card",
              content)
      .option("--look-at", "X,Y,Z",
              "hardware --mode run with --calib: where the viewer looks (world mm); default the "
              "model's centre",
              look_at, cli::numbers<3>("X,Y,Z (three numbers in mm)"))
      .option("--tracker", "ADDRESS:PORT",
              "hardware --mode run, tracked viewer (viewer.tracked): the UDP tracker input",
              tracker, cli::hostPort(cli::PortZero::kRefused, "0.0.0.0:7800"),
              cli::byDefault("0.0.0.0:7800"))
      .option("--trigger-control", "ID",
              "hardware: the cameras' V4L2 vendor control id for external trigger (0x...)",
              trigger_control,
              cli::whole<std::uint32_t>(0, 0xffffffffu, "a V4L2 control id (0x...)",
                                        cli::Radix::kDecimalOrHex),
              cli::byDefault("0"));
  if (auto rc = args.parse(argc, argv)) return *rc;
  // A unit's own clock is CLOCK_MONOTONIC: refused there rather than ignored.
  if (args.has("--clock") && !simulate)
    return args.refuse("--clock", "to be given with --simulate (hardware runs on CLOCK_MONOTONIC)");
  const bool real_time = clock_choice == ClockChoice::Monotonic;
  const sched::ClockCost clock_cost = clock_choice == ClockChoice::Free ? sched::ClockCost::Free
                                      : clock_choice == ClockChoice::Modelled
                                          ? sched::ClockCost::Modelled
                                          : sched::ClockCost::Charged;
  // The job in real time loses its scan's captures to the office's own simulation (the light
  // transport takes several milliseconds a capture on this project's VM, the cameras deliver
  // 120 a second): only the executive alone runs in real time for now (issue 16).
  if (real_time && mode != "timing")
    return args.refuse("--clock",
                       "monotonic only with --mode timing (the simulated office "
                       "cannot light its cameras' captures in real time here)");
  if (real_time && !record_costs.empty())
    return args.refuse("--record-costs", "to be given with a simulated clock, not monotonic");
  if (clock_cost == sched::ClockCost::Modelled && costs_file.empty())
    return args.refuse("--clock",
                       "charged or free, or modelled together with --costs FILE (a profile "
                       "--record-costs wrote)");
  if (!costs_file.empty() && clock_cost != sched::ClockCost::Modelled)
    return args.refuse("--costs", "to be given with --clock modelled");
  if (simulate && mode == "timing" && args.has("--out"))
    return args.refuse("--out",
                       "no --out with --simulate --mode timing, which writes its figures "
                       "to stdout (and files only through --latency-histogram and "
                       "--record-costs)");
  if (!record_costs.empty() && (!simulate || mode == "console"))
    return args.refuse("--record-costs",
                       "to be given with --simulate and a mode that ends (not --mode console)");
  {
    // The files the modes write, against every file given to read.
    std::vector<cli::PathArg> inputs = {{"--unit", unit_file}};
    for (const auto& [option, path] :
         {std::pair<const char*, std::string>{"--installation", installation.value_or("")},
          {"--calib", calib},
          {"--costs", costs_file},
          {"--latency-histogram", histogram},
          {"--content", content}})
      if (!path.empty()) inputs.push_back({option, path});
    std::vector<cli::PathArg> written;
    for (const std::string& name : filesWritten(mode, simulate))
      written.push_back({"--out (" + name + ")", std::filesystem::path(out) / name});
    if (!record_costs.empty()) written.push_back({"--record-costs", record_costs});
    if (auto clash = cli::overlappingPaths(written, inputs)) {
      cli::printError("procamd", *clash);
      return cli::kExitBadInput;
    }
  }
  // The log the jobs below write to (docs/ARCHITECTURE.md, "Logging"); the option messages
  // above and below stay the parser's own stderr lines.
  if (auto logged = logging::setupLogging("procamd", cli::printableMessage); !logged) {
    spdlog::error("{}", logged.error());
    return cli::kExitBadInput;
  }

  host::installDaemonSignalHandlers();
  // A line that rewrites itself on a terminal, stage lines in a pipe or the journal.
  const bool progress = true;
  std::optional<sched::CostProfile> costs;
  if (!costs_file.empty()) {
    auto read = host::readCostProfile(costs_file);
    if (!read) {
      spdlog::error("--costs: {}", read.error());
      return cli::kExitBadInput;
    }
    costs = std::move(*read);
  }
  const sched::CostProfile* task_costs = costs ? &*costs : nullptr;

  if (mode == "console" && simulate) {
    host::ConsoleRunOptions copt;
    copt.unit_file = unit_file;
    const auto office = installationFile(installation, unit_file);
    if (!office) return cli::kExitBadInput;
    copt.installation_file = *office;
    copt.listen = console;
    copt.token = console_token;
    copt.host_names = console_hosts;
    copt.calibration_file = calib;
    copt.out_dir = out;
    copt.seed = seed;
    copt.clock.cost = clock_cost;
    copt.costs = task_costs;
    return host::runConsoleUnit(copt);
  }
  // Without --simulate: the unit's real devices (docs/procamd.md, "Hardware mode").
  if (!simulate) {
    host::HardwareRunOptions hopt;
    hopt.unit_file = unit_file;
    hopt.mode = mode;
    hopt.duration = duration;
    hopt.out_dir = out;
    hopt.frames = static_cast<std::int64_t>(std::max<std::uint64_t>(frames, 1));
    hopt.trigger_control = trigger_control;
    hopt.progress = progress;
    hopt.board = board;
    hopt.views = views;
    hopt.calibration_file = calib;
    hopt.content = content;
    if (look_at) hopt.look_at_mm = cv::Vec3d((*look_at)[0], (*look_at)[1], (*look_at)[2]);
    hopt.tracker_listen = tracker;
    hopt.render_every = render_every;
    return host::runHardware(hopt);
  }
  if (mode == "timing") {
    host::DaemonOptions opts;
    opts.unit_file = unit_file;
    opts.duration = duration;
    opts.latency_histogram = histogram;
    opts.seed = seed;
    opts.progress = progress;
    opts.clock.cost = clock_cost;
    opts.real_time = real_time;
    opts.costs = task_costs;
    opts.record_costs = record_costs;
    return host::runDaemon(opts);
  }

  host::UnitJobOptions job;
  if (mode == "all")
    job.mode = host::JobMode::All;
  else if (mode == "calibrate")
    job.mode = host::JobMode::Calibrate;
  else if (mode == "scan")
    job.mode = host::JobMode::Scan;
  else
    job.mode = host::JobMode::Run;
  // The simulated job's run stage needs a second of frames; hardware takes any count.
  if (frames < 60 || frames > 100000) return args.refuse("--frames", "60 to 100000");
  job.unit_file = unit_file;
  const auto office = installationFile(installation, unit_file);
  if (!office) return cli::kExitBadInput;
  job.installation_file = *office;
  job.calibration_file = calib;
  job.out_dir = out;
  job.run_frames = static_cast<std::int64_t>(frames);
  job.render_every = render_every;
  job.seed = seed;
  job.clock.cost = clock_cost;
  job.costs = task_costs;
  job.record_costs = record_costs;
  job.progress = progress;
  if (args.has("--console") || args.has("--console-token") || args.has("--console-host")) {
    if (job.mode != host::JobMode::Run && job.mode != host::JobMode::All) {
      std::fprintf(stderr,
                   "procamd: --console with --mode %s: the console is served in --mode console, "
                   "run and all\n",
                   mode.c_str());
      return cli::kExitBadInput;
    }
    job.console = console;
    job.console_token = console_token;
    job.console_host_names = console_hosts;
    return host::runJobWithConsole(job);
  }
  return host::runUnitJob(job);
}

}  // namespace

int main(int argc, char** argv) {
  procam::sched::keepHeapResident();  // before the first allocation it is to keep
  return procam::cli::guardedMain("procamd", [&] { return run(argc, argv); });
}
