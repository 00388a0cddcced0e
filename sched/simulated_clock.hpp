#pragma once
// A lockstep simulated clock (in the manner of PX4's lockstep scheduler): time moves only when
// every attached thread waits, and then jumps straight to the earliest deadline. Only one attached
// thread runs at a time; the next to run is the one with the earliest wake time, ties broken by
// the order in which threads began waiting. So the same program and seeds give the same sequence
// of events on every run (I9), however the host schedules the real threads.
//
// Charged mode (DESIGN.md I11) also charges the time the work really takes: while a seated thread
// holds the baton its own clock runs on by the CPU time it uses (CLOCK_THREAD_CPUTIME_ID) times
// cpu_scale, so now() read inside a computation moves, a wait begins at the end of what the
// thread computed, a deadline already passed returns at once (late), and a notification is
// stamped with the notifier's time at the notify. Every seated thread stands for a thread on its
// own core of the target: they run in parallel in unit time (a worker's 33 ms computation does not
// delay the real-time thread's next wake), while the host still runs one at a time in the order
// of their unit times. Charged runs are not reproducible bit for bit (measured costs vary); free
// mode is, and stays the default here. Modelled mode keeps charged mode's rules but a thread's
// clock moves only by what it is told it computed (chargeModelledTime: the executive draws each
// task run's cost from a cost profile a charged run recorded), so a realistic trace is the same
// from the same seed and profile.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

#include "sched/clock.hpp"

namespace procam::sched {

// What computing costs on the clock.
enum class ClockCost {
  Free,      // nothing: time moves only at waits
  Charged,   // the seated thread's CPU time, times cpu_scale
  Modelled,  // what chargeModelledTime says (the executive draws it from a cost profile)
};

struct SimulatedClockOptions {
  ClockCost cost = ClockCost::Free;
  // Unit time per host CPU second (the target's speed against this machine: 2.0 for a CPU half
  // as fast).
  double cpu_scale = 1.0;
  // Unit time per host wall second inside a WallChargedScope (GPU work: the target's GPU
  // against this machine's renderer).
  double gpu_scale = 1.0;
};

class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(TimePoint start = atNanos(0), SimulatedClockOptions options = {});
  ~SimulatedClock() override;
  SimulatedClock(const SimulatedClock&) = delete;
  SimulatedClock& operator=(const SimulatedClock&) = delete;

  // The calling thread's time: in charged mode a seated thread's own clock while it runs, else
  // the clock's (the earliest time any seated thread can still act at).
  TimePoint now() const override;
  TimePoint sleepUntil(TimePoint deadline) override;
  std::unique_ptr<Signal> makeSignal() override;
  std::unique_ptr<Seat> reserveSeat(WakeLatency* latency = nullptr) override;
  bool simulated() const override { return true; }

  const SimulatedClockOptions& options() const { return options_; }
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
  // The participant's own time while it runs (charged mode), and the start of a run.
  std::int64_t localNanos(const Participant& p) const;
  void beginRun(Participant* p);

  const SimulatedClockOptions options_;
  mutable std::mutex mu_;
  std::atomic<std::int64_t> now_ns_;
  std::atomic<std::uint64_t> waits_{0};
  std::vector<Participant*> participants_;
  Participant* holder_ = nullptr;
  std::uint64_t order_ = 0;
};

// Modelled mode: the calling seated thread's computation took `cost` (its clock moves on by it,
// with the rules of charged mode). Does nothing off a modelled simulated clock.
void chargeModelledTime(Nanos cost);

// Inside the scope the calling thread's computation costs nothing on its charged clock: for the
// simulation's own work done on a unit thread (a simulated camera's exposure rendered when the
// capture task dequeues it, the office taking a presented frame, ground truth and probes),
// which on a unit would be physics, not code. Does nothing off a charged simulated clock.
// Scopes nest (only the outermost counts); one that spans a wait excludes only what follows it.
class UnchargedScope {
 public:
  UnchargedScope();
  ~UnchargedScope();
  UnchargedScope(const UnchargedScope&) = delete;
  UnchargedScope& operator=(const UnchargedScope&) = delete;

 private:
  SimulatedClock::Participant* p_ = nullptr;
  std::uint64_t run_ = 0;
  std::int64_t cpu0_ = 0;
};

// Inside the scope the thread is charged its wall time times gpu_scale instead of its CPU time:
// for GL calls up to their fence, whose work a software renderer (llvmpipe) does on threads of its
// own and a unit's GPU beside its CPU. Same rules as UnchargedScope otherwise.
class WallChargedScope {
 public:
  WallChargedScope();
  ~WallChargedScope();
  WallChargedScope(const WallChargedScope&) = delete;
  WallChargedScope& operator=(const WallChargedScope&) = delete;

 private:
  SimulatedClock::Participant* p_ = nullptr;
  const SimulatedClock* clock_ = nullptr;
  std::uint64_t run_ = 0;
  std::int64_t cpu0_ = 0, wall0_ = 0;
};

}  // namespace procam::sched
