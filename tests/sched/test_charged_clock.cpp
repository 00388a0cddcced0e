// The simulated clock in charged mode (DESIGN.md I11): a seated thread's computation costs its
// CPU time on its own clock, other seated threads run in parallel in unit time, and what a
// thread hands over carries the time it was handed over. Work is real CPU time (a spin on
// CLOCK_THREAD_CPUTIME_ID), so the charges below hold however loaded the host is; the slack
// allowed for the clock's own work is a millisecond, as a VM can count a stolen millisecond as a
// thread's CPU time, and still far below the computations whose effect is checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

#include "sched/simulated_clock.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

using std::chrono::milliseconds;
using test::burnCpu;

SimulatedClockOptions charged(double scale = 1.0) {
  return {ClockCost::Charged, scale};
}

TEST(ChargedClock, ComputingMovesTheThreadsOwnClockAndMakesItLate) {
  SimulatedClock clock(atNanos(0), charged());
  auto seat = clock.reserveSeat();
  seat->enter();
  const TimePoint t0 = clock.now();
  burnCpu(milliseconds(5));
  const TimePoint t1 = clock.now();
  EXPECT_GE(t1 - t0, milliseconds(5));
  EXPECT_LT(t1 - t0, milliseconds(500));  // charged CPU, not wall or process time
  // A deadline inside what it computed has passed: the wait returns at once, late.
  const TimePoint woke = clock.sleepUntil(t0 + milliseconds(1));
  EXPECT_GE(woke, t1);
  // A deadline ahead is met exactly (the wait itself costs nothing measurable).
  const TimePoint ahead = woke + milliseconds(10);
  EXPECT_LT(clock.sleepUntil(ahead) - ahead, milliseconds(1));
}

TEST(ChargedClock, TheScaleStandsForASlowerTarget) {
  SimulatedClock clock(atNanos(0), charged(3.0));
  auto seat = clock.reserveSeat();
  seat->enter();
  const TimePoint t0 = clock.now();
  burnCpu(milliseconds(2));
  EXPECT_GE(clock.now() - t0, milliseconds(6));
}

TEST(ChargedClock, FreeModeChargesNothing) {
  SimulatedClock clock(atNanos(7));
  auto seat = clock.reserveSeat();
  seat->enter();
  burnCpu(milliseconds(2));
  EXPECT_EQ(toNanos(clock.now()), 7);
}

// A worker computing 8 ms and a periodic thread waking every millisecond: they stand for two
// cores, so the periodic thread keeps its deadlines while the worker computes, and the worker
// resumes at the end of its own computation.
TEST(ChargedClock, AWorkersComputationDoesNotDelayAnotherThread) {
  SimulatedClock clock(atNanos(0), charged());
  auto periodic_seat = clock.reserveSeat();
  auto worker_seat = clock.reserveSeat();
  std::vector<Nanos> lateness;
  TimePoint worker_done{}, worker_woke{};
  std::thread periodic([&, s = std::move(periodic_seat)]() mutable {
    s->enter();
    for (int i = 1; i <= 20; ++i) {
      const TimePoint deadline = atNanos(i * 1'000'000);
      lateness.push_back(clock.sleepUntil(deadline) - deadline);
    }
  });
  std::thread worker([&, s = std::move(worker_seat)]() mutable {
    s->enter();
    burnCpu(milliseconds(8));
    worker_done = clock.now();
    worker_woke = clock.sleepUntil(atNanos(2'000'000));  // already past for the worker
  });
  periodic.join();
  worker.join();
  ASSERT_EQ(lateness.size(), 20u);
  for (std::size_t i = 0; i < lateness.size(); ++i)
    EXPECT_LT(lateness[i], milliseconds(1)) << "wake " << i + 1;
  EXPECT_GE(worker_done, atNanos(8'000'000));
  EXPECT_GE(worker_woke, worker_done);
}

// A notification made after 3 ms of computing wakes the waiter at 3 ms, not at the time the
// notifier's run began.
TEST(ChargedClock, ANotificationCarriesTheNotifiersTime) {
  SimulatedClock clock(atNanos(0), charged());
  auto signal = clock.makeSignal();
  auto waiter_seat = clock.reserveSeat();
  auto notifier_seat = clock.reserveSeat();
  TimePoint notified_at{}, woke{};
  std::thread waiter([&, s = std::move(waiter_seat)]() mutable {
    s->enter();
    EXPECT_TRUE(signal->waitUntil(atNanos(1'000'000'000)));
    woke = clock.now();
  });
  std::thread notifier([&, s = std::move(notifier_seat)]() mutable {
    s->enter();
    burnCpu(milliseconds(3));
    notified_at = clock.now();
    signal->notify();
    clock.sleepUntil(atNanos(100'000'000));
  });
  waiter.join();
  notifier.join();
  EXPECT_GE(notified_at, atNanos(3'000'000));
  EXPECT_GE(woke, notified_at);
  EXPECT_LT(woke - notified_at, milliseconds(1));
}

// A waiter that computed past the notifier's time resumes at the end of its own computation.
TEST(ChargedClock, ANotificationDoesNotSendAWaiterBackInTime) {
  SimulatedClock clock(atNanos(0), charged());
  auto signal = clock.makeSignal();
  auto waiter_seat = clock.reserveSeat();
  auto notifier_seat = clock.reserveSeat();
  TimePoint computed{}, woke{};
  std::thread waiter([&, s = std::move(waiter_seat)]() mutable {
    s->enter();
    burnCpu(milliseconds(6));
    computed = clock.now();
    signal->waitUntil(atNanos(1'000'000'000));
    woke = clock.now();
  });
  std::thread notifier([&, s = std::move(notifier_seat)]() mutable {
    s->enter();
    clock.sleepUntil(atNanos(1'000'000));
    signal->notify();
    clock.sleepUntil(atNanos(100'000'000));
  });
  waiter.join();
  notifier.join();
  EXPECT_GE(woke, computed);
}

// The simulation's own work done on a unit thread (a camera's exposure, ground truth) is not
// the unit's: inside an UnchargedScope it costs nothing, nested scopes count once, and what
// the thread computes outside is charged as before.
TEST(ChargedClock, UnchargedWorkCostsNothing) {
  SimulatedClock clock(atNanos(0), charged());
  auto seat = clock.reserveSeat();
  seat->enter();
  const TimePoint t0 = clock.now();
  {
    UnchargedScope outer;
    burnCpu(milliseconds(4));
    {
      UnchargedScope inner;
      burnCpu(milliseconds(4));
    }
    burnCpu(milliseconds(4));
  }
  EXPECT_LT(clock.now() - t0, milliseconds(1));
  burnCpu(milliseconds(3));
  EXPECT_GE(clock.now() - t0, milliseconds(3));
}

// GPU work is charged its wall time times the GPU scale, whatever CPU the calling thread used:
// a thread that sleeps 5 ms on the host inside the scope (no CPU at all) is 10 ms on at scale 2.
TEST(ChargedClock, WallChargedWorkCostsItsWallTimeTimesTheGpuScale) {
  SimulatedClock clock(atNanos(0), {ClockCost::Charged, 1.0, 2.0});
  auto seat = clock.reserveSeat();
  seat->enter();
  const TimePoint t0 = clock.now();
  {
    WallChargedScope gpu;
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_GE(clock.now() - t0, milliseconds(10));
  EXPECT_LT(clock.now() - t0, milliseconds(500));
}

TEST(ChargedClock, ChargeScopesChangeNothingOnTheFreeClock) {
  SimulatedClock clock(atNanos(5));
  auto seat = clock.reserveSeat();
  seat->enter();
  {
    WallChargedScope gpu;
    std::this_thread::sleep_for(milliseconds(2));
  }
  {
    UnchargedScope sim;
    burnCpu(milliseconds(2));
  }
  EXPECT_EQ(toNanos(clock.now()), 5);
}

// Reading the clock is not the unit's work: a thread that reads its own time many times (a
// system call each: about a microsecond on this project's VM, several on a sandboxed host) is
// charged a small part of what the readings cost it. Read until they have cost 20 ms of the
// thread's CPU time, so that a host whose thread clock ticks coarsely still measures it; the best
// of three tries, as a VM can count stolen time as the thread's.
TEST(ChargedClock, ReadingTheClockIsNotCharged) {
  SimulatedClock clock(atNanos(0), charged());
  auto seat = clock.reserveSeat();
  seat->enter();
  double best_fraction = 1e9;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::int64_t cpu_before = test::threadCpuNanos();
    const TimePoint t0 = clock.now();
    TimePoint last = t0;
    int readings = 0;
    while (test::threadCpuNanos() - cpu_before < 20'000'000) {
      for (int i = 0; i < 100; ++i, ++readings) {
        const TimePoint t = clock.now();
        EXPECT_GE(t, last);  // never back
        last = t;
      }
    }
    const std::int64_t spent = test::threadCpuNanos() - cpu_before;
    const std::int64_t charged_for_reading = toNanos(clock.now()) - toNanos(t0);
    // The loop's own readings of the thread clock (one per hundred) are charged as work.
    best_fraction = std::min(best_fraction,
                             static_cast<double>(charged_for_reading) / static_cast<double>(spent));
    EXPECT_GT(readings, 100);
  }
  // Uncompensated the fraction is 1; about a tenth is left here (the loop, and readings dearer
  // than the mean).
  std::printf("readings charged %.3f of what they cost the thread\n", best_fraction);
  EXPECT_LT(best_fraction, 0.5);
}

}  // namespace
}  // namespace procam::sched
