#pragma once
// The one clock that every timed wait in procam goes through. Two implementations:
// MonotonicClock (CLOCK_MONOTONIC, absolute clock_nanosleep) on units, and SimulatedClock, a
// lockstep clock on which time only moves when every attached thread waits.
#include <memory>

#include "sched/time.hpp"

namespace procam::sched {

class WakeLatency;

// A binary semaphore bound to a clock: notify() from any thread, one waiter. Notifications are
// sticky until a wait consumes them, so none is lost. On the simulated clock a waiter with no
// deadline does not hold time back; a notified one resumes at the notifier's time.
class Signal {
 public:
  virtual ~Signal() = default;
  virtual void notify() = 0;
  // True when notified, false when the deadline passed first.
  virtual bool waitUntil(TimePoint deadline) = 0;
  virtual void wait() = 0;
};

// A thread's place on the clock. The thread that starts another thread reserves a seat for it
// (so that, in simulation, time cannot move before the new thread exists), hands it over, and the
// new thread calls enter() before its first wait. Destroying the seat leaves the clock.
class Seat {
 public:
  virtual ~Seat() = default;
  virtual void enter() = 0;
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimePoint now() const = 0;
  // Sleeps until the absolute deadline; returns the time of waking (>= deadline on a good day,
  // later by the wake latency). A deadline in the past returns at once.
  virtual TimePoint sleepUntil(TimePoint deadline) = 0;
  virtual std::unique_ptr<Signal> makeSignal() = 0;
  // `latency`, when given, delays every timed wake of the seat's thread: on the simulated clock it
  // is the injected scheduling latency; the monotonic clock ignores it (the kernel supplies its
  // own).
  virtual std::unique_ptr<Seat> reserveSeat(WakeLatency* latency = nullptr) = 0;
  // True when time is simulated (tests and the simulated office).
  virtual bool simulated() const = 0;
};

}  // namespace procam::sched
