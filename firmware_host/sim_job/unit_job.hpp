#pragma once
// procamd's main job on the simulated office: calibrate the unit's devices with a chessboard held
// at poses in the room, scan the office with structured light and build the display-surface
// model, then display a test scene to a viewer walking along the installation's path while the
// unit keeps scanning with patterns hidden in the display slots; half way the board on the desk is
// moved (the model and the display must follow), later a projector is turned by a degree
// (autocalibration must bring it back). Everything is measured against the simulation's ground
// truth and written to the output folder: report.md with its pictures, the calibration (YAML),
// the model (PLY).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_host/cli/endpoint.hpp"
#include "sched/cost_profile.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::console {
class JobConsole;
}

namespace procam::host {

enum class JobMode { All, Calibrate, Scan, Run };

struct UnitJobOptions {
  std::string unit_file;
  std::string installation_file;
  std::filesystem::path out_dir = "out";
  JobMode mode = JobMode::All;
  std::string calibration_file;    // scan and run without calibrate: the calibration to use
  std::int64_t run_frames = 600;   // the display phase (frames of the unit's 60 Hz)
  std::int64_t render_every = 60;  // full GPU renders at least every N frames (job_display)
  bool move_board = true;          // half way through the run
  bool knock_projector = true;     // after the board: autocalibration
  std::uint64_t seed = 1;
  // The unit's clock: charged (work takes the time it takes: the figures say whether the unit
  // keeps 60 Hz) or free (work costs nothing: the same run, bit for bit, every time).
  sched::SimulatedClockOptions clock;
  const sched::CostProfile* costs = nullptr;  // --clock modelled: what each task costs
  std::string record_costs;  // where to write the display stage's task costs, or ""
  bool progress = false;     // stage and frame progress (logging/progress.hpp)
  cli::HostPort console;     // where runJobWithConsole (console_run.hpp) serves the console
  std::string console_token;
  std::vector<std::string> console_host_names;  // --console-host
  // The diagnostics console's backend for the job (console_run.hpp serves it): the display
  // stage hands it its run's hooks (console::JobConsole::wrap). nullptr: no console.
  console::JobConsole* live_console = nullptr;
};

// The process exit code: 0 done, 1 a stage failed, 2 bad input (an error logged).
int runUnitJob(const UnitJobOptions& options);

}  // namespace procam::host
