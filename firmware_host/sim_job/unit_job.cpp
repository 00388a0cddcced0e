#include "firmware_host/sim_job/unit_job.hpp"

#include <cstdio>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/logging/progress.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "sched/cost_profile.hpp"
#include "vision/atomic_file.hpp"

namespace procam::host {

void JobProgress::enter(const std::string& stage) {
  if (stage == stage_) return;
  stage_ = stage;
  stage_began_ = std::chrono::steady_clock::now();
}

void JobProgress::update(const std::string& stage, const std::string& text) {
  if (!enabled_) return;
  enter(stage);
  logging::progress(stage, text);
  open_ = true;
}

void JobProgress::count(const std::string& stage, const std::string& what, std::int64_t done,
                        std::int64_t total) {
  if (!enabled_) return;
  enter(stage);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_began_).count();
  logging::progressCount(stage, what, done, total, elapsed);
  open_ = true;
}

void JobProgress::done() {
  if (enabled_ && open_) logging::endProgress();
  open_ = false;
}

namespace {

const char* modeName(JobMode m) {
  switch (m) {
    case JobMode::All:
      return "all";
    case JobMode::Calibrate:
      return "calibrate";
    case JobMode::Scan:
      return "scan";
    case JobMode::Run:
      return "run";
  }
  return "?";
}

// People in the office stand still while the board is calibrated, as a technician would ask:
// calibration trusts each board pose's code sets whole. During the scan and run stages they
// walk; motion inside a code set is found and its pixels kept out of the model there
// (vision/motion_mask.hpp). Returns the objects held (those with a path).
std::vector<std::string> holdPeopleStill(unit::SimUnit& unit) {
  std::vector<std::string> held;
  for (const auto& o : unit.world().installation().objects)
    if (!o.path.waypoints.empty() && unit.world().setWalking(o.name, false)) held.push_back(o.name);
  return held;
}

void letPeopleWalk(unit::SimUnit& unit, const std::vector<std::string>& held) {
  // Only the people holdPeopleStill stopped, by the names it found: walking again cannot fail.
  for (const auto& name : held) (void)unit.world().setWalking(name, true);
}

std::expected<void, std::string> runStages(JobContext& c) {
  const JobMode mode = c.options.mode;
  if (mode == JobMode::All || mode == JobMode::Calibrate) {
    const auto held = holdPeopleStill(*c.unit);
    auto r = runCalibrateStage(c);
    letPeopleWalk(*c.unit, held);
    if (!r) return r;
  }
  if (stopRequested() || mode == JobMode::Calibrate) return {};
  if (auto r = runScanStage(c); !r) return r;
  if (stopRequested() || mode == JobMode::Scan) return {};
  return runDisplayStage(c);
}

}  // namespace

int runUnitJob(const UnitJobOptions& o) {
  if (o.mode != JobMode::All && o.mode != JobMode::Calibrate && o.calibration_file.empty()) {
    spdlog::error("--mode {} needs --calib FILE (written by --mode calibrate)", modeName(o.mode));
    return cli::kExitBadInput;
  }
  auto unit = hw::loadUnitFile(o.unit_file);
  if (!unit) {
    spdlog::error("{}", unit.error());
    return cli::kExitBadInput;
  }
  auto inst = hw::sim::loadInstallationFile(o.installation_file);
  if (!inst) {
    spdlog::error("{}", inst.error());
    return cli::kExitBadInput;
  }
  // A given calibration is checked before anything is written.
  std::optional<unit::UnitCalibration> given;
  if (o.mode != JobMode::All && o.mode != JobMode::Calibrate) {
    auto calib = unit::readUnitCalibration(o.calibration_file);
    if (!calib) {
      spdlog::error("--calib: {}", calib.error());
      return cli::kExitBadInput;
    }
    if (calib->cameras.size() != unit->cameras.size() ||
        calib->projectors.size() != unit->projectors.size()) {
      spdlog::error(
          "--calib {}: has {} camera(s) and {} projector(s); expected the unit's ({}): {} and {}",
          o.calibration_file, calib->cameras.size(), calib->projectors.size(), o.unit_file,
          unit->cameras.size(), unit->projectors.size());
      return cli::kExitBadInput;
    }
    given = std::move(*calib);
  }
  auto out = OutputDir::open(o.out_dir);
  if (!out) {
    spdlog::error("--out: {}", out.error());
    return OutputDir::openFailureCode(o.out_dir);
  }
  JobContext c{.options = o,
               .out = *out,
               .unit_desc = *unit,
               .installation = *inst,
               .board = {},
               .unit = nullptr,
               .calibration = std::move(given),
               .model = std::nullopt,
               .report = JobReport("procamd on " + unit->name + " in " + inst->name),
               .progress = JobProgress(o.progress),
               .wall = {},
               .started = {},
               .wake = {},
               .tasks = {},
               .runs = 0};
  c.started = c.wall.now();
  // The chessboard's print lives in the output folder: the light transport reads it from there.
  if (auto r = unit::addSimChessboard(c.installation, c.board, o.out_dir); !r) {
    spdlog::error("calibration board: {}", r.error());
    return cli::kExitFailure;
  }
  unit::SimUnitOptions uopt;
  uopt.seed = o.seed;
  uopt.clock = o.clock;
  uopt.costs = o.costs;
  uopt.clock.cpu_scale = c.unit_desc.target.cpu_scale;  // the machine the figures stand for
  uopt.clock.gpu_scale = c.unit_desc.target.gpu_scale;
  auto sim = unit::SimUnit::create(c.unit_desc, c.installation, uopt);
  if (!sim) {
    spdlog::error("{}", sim.error());
    return cli::kExitBadInput;
  }
  c.unit = std::move(*sim);
  std::printf("procamd: unit %s, office %s, mode %s, output %s\n", unit->name.c_str(),
              inst->name.c_str(), modeName(o.mode), o.out_dir.c_str());

  auto done = runStages(c);
  c.progress.done();
  if (done && !o.record_costs.empty()) {
    const auto text = sched::CostProfile::fromStats(c.tasks).text();
    if (auto w = vision::writeBytesAtomically(o.record_costs, text); !w)
      done = std::unexpected("--record-costs: " + w.error());
  }
  if (auto r = reportTiming(c); !r && done) done = std::unexpected(r.error());
  // A signal's stop is not an error: the stage it ended says where (its message when it ended
  // one that had not finished), and nothing says done.
  const bool stopped = stopRequested();
  if (!done && !stopped) c.report.section("Stopped by an error", done.error() + "\n");
  if (stopped)
    c.report.section("Stopped", "A signal asked the unit to stop" +
                                    (done ? std::string(".") : ": " + done.error() + ".") + "\n");
  char tail[128];
  std::snprintf(tail, sizeof tail, "%.1f s wall in all.\n", c.wallSeconds());
  c.report.section("Run", tail);
  if (auto r = c.report.write(c.out); !r) {
    spdlog::error("{}", r.error());
    return cli::kExitFailure;
  }
  if (stopped) {
    std::printf("procamd: stopped by a signal after %.1f s%s; report: %s\n", c.wallSeconds(),
                done ? "" : (" (" + done.error() + ")").c_str(), (o.out_dir / "report.md").c_str());
    return cli::kExitOk;
  }
  if (!done) {
    spdlog::error("{}", done.error());
    return cli::kExitFailure;
  }
  std::printf("procamd: done in %.1f s; report: %s\n", c.wallSeconds(),
              (o.out_dir / "report.md").c_str());
  return cli::kExitOk;
}

}  // namespace procam::host
