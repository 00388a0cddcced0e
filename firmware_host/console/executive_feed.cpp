#include "firmware_host/console/executive_feed.hpp"

#include <algorithm>

namespace procam::console {

LatencyView latencyView(const sched::LatencyHistogram& h) {
  LatencyView v;
  v.count = h.count();
  v.overflow = h.overflow();
  v.min_us = h.minUs();
  v.avg_us = h.averageUs();
  v.p99_us = h.percentileUs(0.99);
  v.max_us = h.maxUs();
  // Only the buckets up to the largest sample can hold any (later ones go to overflow).
  const int last = std::min(static_cast<int>(h.maxUs()), sched::LatencyHistogram::kBuckets - 1);
  for (int us = 0; h.count() > 0 && us <= last; ++us)
    if (const std::uint64_t n = h.bucket(us); n > 0) v.buckets.push_back({us, n});
  return v;
}

std::vector<TaskView> taskViews(const std::vector<sched::TaskStats>& tasks) {
  std::vector<TaskView> out;
  out.reserve(tasks.size());
  for (const auto& t : tasks) {
    TaskView v;
    v.name = t.name;
    v.runs = t.runs;
    v.overruns = t.overruns;
    v.slips = t.slips;
    v.deferred = t.deferred;
    v.budget_us = sched::toMicros(t.budget);
    v.max_us = sched::toMicros(t.max);
    v.p50_us = t.run_times.percentileUs(0.5);
    v.p99_us = t.run_times.percentileUs(0.99);
    v.mean_us = t.runs ? sched::toMicros(t.total) / static_cast<double>(t.runs) : 0.0;
    out.push_back(std::move(v));
  }
  return out;
}

CounterSample counterSample(const sched::ExecutiveStats& s, double t_s, std::uint64_t usb_errors) {
  CounterSample c;
  c.frame = s.frames;
  c.t_s = t_s;
  for (const auto& t : s.tasks) {
    c.overruns += t.overruns;
    c.slips += t.slips;
  }
  c.invalidated = s.invalidated;
  c.dropped_frames = static_cast<std::uint64_t>(s.frames_skipped);
  c.usb_errors = usb_errors;
  return c;
}

ExecutiveConsoleFeed::ExecutiveConsoleFeed(FeedOptions options)
    : options_(options), latest_(std::make_shared<const sched::ExecutiveStats>()) {
  if (options_.history == 0) options_.history = 1;
}

void ExecutiveConsoleFeed::update(const sched::ExecutiveStats& stats, sched::TimePoint now,
                                  std::uint64_t usb_errors) {
  // The copy is made, and the previous snapshot freed, outside the lock.
  std::shared_ptr<const sched::ExecutiveStats> next =
      std::make_shared<const sched::ExecutiveStats>(stats);
  const CounterSample sample =
      counterSample(stats, static_cast<double>(sched::toNanos(now)) / 1e9, usb_errors);
  {
    std::lock_guard lock(mu_);
    has_data_ = true;
    last_ = now;
    latest_.swap(next);
    history_.push_back(sample);
    while (history_.size() > options_.history) history_.pop_front();
  }
}

std::shared_ptr<const sched::ExecutiveStats> ExecutiveConsoleFeed::snapshot() const {
  std::lock_guard lock(mu_);
  return latest_;
}

bool ExecutiveConsoleFeed::hasData() const {
  std::lock_guard lock(mu_);
  return has_data_;
}

std::int64_t ExecutiveConsoleFeed::frames() const {
  return snapshot()->frames;
}

double ExecutiveConsoleFeed::uptimeS() const {
  std::lock_guard lock(mu_);
  // The unit clock starts at the daemon's start (0 on the simulated clock).
  return static_cast<double>(sched::toNanos(last_)) / 1e9;
}

sched::ExecutiveStats ExecutiveConsoleFeed::latest() const {
  return *snapshot();
}

LatencyView ExecutiveConsoleFeed::latency() const {
  return latencyView(snapshot()->wake);
}

std::vector<TaskView> ExecutiveConsoleFeed::tasks() const {
  return taskViews(snapshot()->tasks);
}

std::vector<CounterSample> ExecutiveConsoleFeed::counters() const {
  std::lock_guard lock(mu_);
  return {history_.begin(), history_.end()};
}

}  // namespace procam::console
