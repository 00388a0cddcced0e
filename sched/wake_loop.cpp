#include "sched/wake_loop.hpp"

namespace procam::sched {

WakeLoopResult runWakeLoop(Clock& clock, Nanos period, std::int64_t count,
                           LatencyHistogram& histogram) {
  WakeLoopResult r;
  TimePoint deadline = clock.now() + period;
  for (std::int64_t i = 0; i < count; ++i) {
    const TimePoint woke = clock.sleepUntil(deadline);
    histogram.add(woke - deadline);
    ++r.wakes;
    deadline += period;
    while (deadline <= woke) {
      deadline += period;
      ++r.missed_slots;
    }
  }
  return r;
}

}  // namespace procam::sched
