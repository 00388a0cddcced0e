#pragma once
// The executive's periodic wake, on its own: absolute deadlines advanced by the period (never
// now + period), latency = wake time - deadline, deadlines that passed while asleep counted as
// missed slots. `procam timing` runs it to compare with cyclictest on the same machine.
#include <cstdint>

#include "sched/clock.hpp"
#include "sched/latency_histogram.hpp"

namespace procam::sched {

struct WakeLoopResult {
  std::int64_t wakes = 0;
  std::int64_t missed_slots = 0;  // deadlines skipped because a wake came a whole period late
};

WakeLoopResult runWakeLoop(Clock& clock, Nanos period, std::int64_t count,
                           LatencyHistogram& histogram);

}  // namespace procam::sched
