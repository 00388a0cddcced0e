#pragma once
// The executive's figures for the console, kept off the real-time path. The daemon's diagnostics
// task (a worker task, never the real-time thread) calls update() with sched::Executive::stats();
// the feed keeps the latest snapshot and a bounded history of the counters under its own mutex.
// The HTTP threads read only the feed, so a slow or stalled browser can never hold up the
// executive: the executive's own statistics path stays its lock-free ring (I10).
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "firmware_host/console/console_backend.hpp"
#include "sched/task_stats.hpp"
#include "sched/time.hpp"

namespace procam::console {

struct FeedOptions {
  std::size_t history = 600;  // counter samples kept (at the diagnostics rate of 2 Hz: 5 min)
};

class ExecutiveConsoleFeed {
 public:
  explicit ExecutiveConsoleFeed(FeedOptions options = {});

  // One diagnostics run: `now` on the unit's clock; usb_errors from the projector controllers
  // (the executive does not see USB). Cheap: a copy of the snapshot and one history entry.
  void update(const sched::ExecutiveStats& stats, sched::TimePoint now,
              std::uint64_t usb_errors = 0);

  bool hasData() const;
  std::int64_t frames() const;
  double uptimeS() const;
  sched::ExecutiveStats latest() const;  // default-constructed before the first update
  LatencyView latency() const;
  std::vector<TaskView> tasks() const;
  std::vector<CounterSample> counters() const;

 private:
  std::shared_ptr<const sched::ExecutiveStats> snapshot() const;

  FeedOptions options_;
  mutable std::mutex mu_;
  bool has_data_ = false;
  sched::TimePoint last_{};
  // A snapshot shared with readers: they take the pointer under the lock and read it after, so
  // the unit's diagnostics task never waits on an HTTP thread's copy (the HTTP threads run at a
  // low priority and may be preempted while they read).
  std::shared_ptr<const sched::ExecutiveStats> latest_;
  std::deque<CounterSample> history_;
};

// The histogram as the console shows it (exposed for tests and other feeds).
LatencyView latencyView(const sched::LatencyHistogram& h);
std::vector<TaskView> taskViews(const std::vector<sched::TaskStats>& tasks);
CounterSample counterSample(const sched::ExecutiveStats& s, double t_s, std::uint64_t usb_errors);

}  // namespace procam::console
