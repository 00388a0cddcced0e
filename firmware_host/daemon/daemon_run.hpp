#pragma once
// The body of procamd, callable from tests: load the unit, build and validate its plan, run the
// executive on the simulated clock for a duration and print the timing statistics (hardware
// timing runs through host/hardware_run.hpp).
#include <cstdint>
#include <expected>
#include <string>

#include "sched/cost_profile.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/time.hpp"

namespace procam::host {

struct DaemonOptions {
  std::string unit_file;
  sched::Nanos duration{10'000'000'000};
  std::string latency_histogram;  // simulation only
  std::uint64_t seed = 1;
  bool progress = false;  // frame progress while a long simulation runs (logging/progress.hpp)
  // What computing costs on the simulated clock (issue 16): charged by default for the timing
  // figures, free for runs that must repeat bit for bit.
  sched::SimulatedClockOptions clock{sched::ClockCost::Charged, 1.0};
  // The host's CLOCK_MONOTONIC instead (`clock` unused): the executive in real time, its
  // real-time thread SCHED_FIFO where permitted.
  bool real_time = false;
  const sched::CostProfile* costs = nullptr;  // --clock modelled
  std::string record_costs;                   // where to write the run's task costs, or ""
};

// Returns the process exit code: 0 ran, 1 the plan violates the unit's limits, 2 bad input.
int runDaemon(const DaemonOptions& options);

// A cost profile file (--costs) through procam's bounded reader.
std::expected<sched::CostProfile, std::string> readCostProfile(const std::string& path);

}  // namespace procam::host
