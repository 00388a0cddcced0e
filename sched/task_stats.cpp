#include "sched/task_stats.hpp"

#include <algorithm>
#include <cstdio>

namespace procam::sched {

void TaskStats::merge(const TaskStats& o) {
  if (o.runs > 0 && (runs == 0 || o.min < min)) min = o.min;
  runs += o.runs;
  overruns += o.overruns;
  slips += o.slips;
  deferred += o.deferred;
  max = std::max(max, o.max);
  total += o.total;
  run_times.merge(o.run_times);
}

std::string ExecutiveStats::report() const {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "frames %lld (skipped %lld), triggers %llu, invalidated captures %llu "
                "(late %llu, skipped frame %llu)\n",
                static_cast<long long>(frames), static_cast<long long>(frames_skipped),
                static_cast<unsigned long long>(triggers),
                static_cast<unsigned long long>(invalidated),
                static_cast<unsigned long long>(invalid_late),
                static_cast<unsigned long long>(invalid_skipped));
  out += line;
  out += "wake latency: " + wake.summary() + "\n";
  std::snprintf(line, sizeof line, "frame lock: %s, period %.1f ns, last phase error %.2f us\n",
                lockStateName(lock_state), lock_period_ns, toMicros(lock_phase_error));
  out += line;
  std::snprintf(line, sizeof line, "%-14s %8s %10s %10s %10s %10s %10s %10s %8s %6s %8s\n", "task",
                "runs", "budget us", "min us", "avg us", "p50 us", "p99 us", "max us", "overrun",
                "slip", "deferred");
  out += line;
  for (const auto& t : tasks) {
    const double avg = t.runs ? toMicros(t.total) / static_cast<double>(t.runs) : 0;
    std::snprintf(
        line, sizeof line,
        "%-14s %8llu %10.1f %10.1f %10.1f %10.1f %10.1f %10.1f %8llu %6llu %8llu\n", t.name.c_str(),
        static_cast<unsigned long long>(t.runs), toMicros(t.budget), toMicros(t.min), avg,
        t.run_times.percentileUs(0.5), t.run_times.percentileUs(0.99), toMicros(t.max),
        static_cast<unsigned long long>(t.overruns), static_cast<unsigned long long>(t.slips),
        static_cast<unsigned long long>(t.deferred));
    out += line;
  }
  if (ring_dropped) out += "statistics ring dropped " + std::to_string(ring_dropped) + " samples\n";
  std::snprintf(line, sizeof line, "event trace hash %016llx\n",
                static_cast<unsigned long long>(trace_hash));
  out += line;
  return out;
}

}  // namespace procam::sched
