#pragma once
// Per-task and per-run statistics the executive keeps (ArduPilot's AP_Scheduler keeps the same
// separation: a task that ran too long is an overrun; one that started two or more periods
// after its release is a slip; optional work that was superseded before it started is deferred).
#include <cstdint>
#include <string>
#include <vector>

#include "sched/frame_lock.hpp"
#include "sched/latency_histogram.hpp"
#include "sched/run_time_histogram.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::sched {

struct TaskStats {
  std::string name;
  std::uint64_t runs = 0;
  std::uint64_t overruns = 0;
  std::uint64_t slips = 0;
  std::uint64_t deferred = 0;
  Nanos min{0}, max{0}, total{0};
  Nanos budget{0};
  RunTimeHistogram run_times;  // every run's duration on the unit's clock (p50, p99)

  // Adds another run's figures of the same task (the budget stays this one's).
  void merge(const TaskStats& other);
};

struct ExecutiveStats {
  std::int64_t frames = 0;          // frames processed
  std::int64_t frames_skipped = 0;  // frames wholly passed while the real-time thread was late
  std::uint64_t triggers = 0;       // triggers fired
  std::uint64_t invalidated = 0;    // captures tagged invalid, all reasons
  std::uint64_t invalid_late = 0;
  std::uint64_t invalid_skipped = 0;
  std::uint64_t ring_dropped = 0;  // samples lost because the statistics ring was full
  LatencyHistogram wake;           // every timed wake of the real-time thread
  std::vector<TaskStats> tasks;
  LockState lock_state = LockState::Unlocked;
  double lock_period_ns = 0;
  Nanos lock_phase_error{0};
  std::uint64_t trace_hash = 0;

  std::string report() const;  // a human-readable multi-line summary
};

}  // namespace procam::sched
