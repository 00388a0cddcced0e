#pragma once
// A lockstep simulated clock (in the manner of PX4's lockstep scheduler): time moves only when
// every attached thread waits, and then jumps straight to the earliest deadline. Only one attached
// thread runs at a time; the next to run is the one with the earliest wake time, ties broken by
// the order in which threads began waiting. So the same program and seeds give the same sequence
// of events on every run (I9), however the host schedules the real threads.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

#include "sched/clock.hpp"

namespace procam::sched {

class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(TimePoint start = atNanos(0));
  ~SimulatedClock() override;
  SimulatedClock(const SimulatedClock&) = delete;
  SimulatedClock& operator=(const SimulatedClock&) = delete;

  TimePoint now() const override { return atNanos(now_ns_.load(std::memory_order_acquire)); }
  TimePoint sleepUntil(TimePoint deadline) override;
  std::unique_ptr<Signal> makeSignal() override;
  std::unique_ptr<Seat> reserveSeat(WakeLatency* latency = nullptr) override;
  bool simulated() const override { return true; }

  // Number of timed waits served; a cheap progress figure for benchmarks.
  std::uint64_t waits() const { return waits_.load(std::memory_order_relaxed); }

  struct Participant;  // one per attached thread (public for the implementation's helpers)

 private:
  friend class SimSeat;
  friend class SimSignal;

  // All below with mu_ held.
  void attach(Participant* p);
  void detach(Participant* p);
  void passBaton();  // the holder yields: pick the next participant and advance time to it
  void awaitBaton(std::unique_lock<std::mutex>& lock, Participant* p);
  void markRunnable(Participant* p, TimePoint at);
  Participant* current() const;

  mutable std::mutex mu_;
  std::atomic<std::int64_t> now_ns_;
  std::atomic<std::uint64_t> waits_{0};
  std::vector<Participant*> participants_;
  Participant* holder_ = nullptr;
  std::uint64_t order_ = 0;
};

}  // namespace procam::sched
