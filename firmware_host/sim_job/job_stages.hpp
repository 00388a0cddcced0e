#pragma once
// The stages of procamd's simulated job (unit_job.hpp) and what they hand each other.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "firmware_host/daemon/job_report.hpp"
#include "firmware_host/daemon/output_dir.hpp"
#include "firmware_host/daemon/scan_projectors.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/sim_job/unit_job.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/sim/installation.hpp"
#include "hw/unit_description.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/task_stats.hpp"

namespace procam::host {

// The job's progress ("procamd: [scan] wall_north 3/5 ..."), when the options ask for it:
// logging::progress draws it on a terminal and logs it elsewhere (logging/progress.hpp).
class JobProgress {
 public:
  explicit JobProgress(bool enabled) : enabled_(enabled) {}
  void update(const std::string& stage, const std::string& text);
  // `done` of `total` `what`s through `stage`, with the stage's elapsed wall time and an
  // estimate of what is left (logging::progressCount).
  void count(const std::string& stage, const std::string& what, std::int64_t done,
             std::int64_t total);
  void done();

 private:
  bool enabled_;
  bool open_ = false;
  std::string stage_;  // the stage of the last update, and when it began
  std::chrono::steady_clock::time_point stage_began_{};
  void enter(const std::string& stage);
};

struct JobContext {
  const UnitJobOptions& options;
  OutputDir out;
  hw::UnitDescription unit_desc;
  hw::sim::Installation installation;
  unit::SimChessboard board;
  std::unique_ptr<unit::SimUnit> unit;
  std::optional<unit::UnitCalibration> calibration;
  std::optional<unit::SurfaceModel> model;
  JobReport report;
  JobProgress progress;
  sched::MonotonicClock wall;  // wall time, for the report's figures only
  sched::TimePoint started{};

  // The display stage's executive runs, added up (each SimUnit::run starts a new executive).
  sched::LatencyHistogram wake;
  std::vector<sched::TaskStats> tasks;
  std::int64_t runs = 0;

  double wallSeconds() const;
  void absorbRun(const sched::ExecutiveStats& run);
};

std::expected<void, std::string> runCalibrateStage(JobContext& c);
std::expected<void, std::string> runScanStage(JobContext& c);
std::expected<void, std::string> runDisplayStage(JobContext& c);
// Timing figures of everything the unit ran: invariants, counters, slot timeline, histogram.
std::expected<void, std::string> reportTiming(JobContext& c);

}  // namespace procam::host
