#pragma once
#include "sched/clock.hpp"

namespace procam::sched {

// CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep, TIMER_ABSTIME), so that a
// periodic loop advancing its deadline by the period never accumulates drift. The same clock
// timestamps GPIO line events (Linux >= 5.7) and V4L2 buffers with the monotonic flag.
class MonotonicClock final : public Clock {
 public:
  TimePoint now() const override;
  TimePoint sleepUntil(TimePoint deadline) override;
  std::unique_ptr<Signal> makeSignal() override;
  std::unique_ptr<Seat> reserveSeat(WakeLatency* latency = nullptr) override;
  bool simulated() const override { return false; }
};

}  // namespace procam::sched
