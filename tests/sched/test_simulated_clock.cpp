// The lockstep clock: time moves only when every seated thread waits, wakes come in deadline
// order, and the interleaving is the same on every run.
#include <gtest/gtest.h>

#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sched/monotonic_clock.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"

namespace procam::sched {
namespace {

TEST(SimulatedClock, SleepJumpsStraightToTheDeadline) {
  SimulatedClock clock(atNanos(5));
  EXPECT_EQ(toNanos(clock.now()), 5);
  EXPECT_EQ(toNanos(clock.sleepUntil(atNanos(1'000'000'000))), 1'000'000'000);
  EXPECT_EQ(toNanos(clock.now()), 1'000'000'000);
}

TEST(SimulatedClock, PastDeadlineReturnsAtOnceWithoutLatency) {
  SimulatedClock clock(atNanos(100));
  FixedWakeLatency latency(Nanos(7));
  auto seat = clock.reserveSeat(&latency);
  seat->enter();
  EXPECT_EQ(toNanos(clock.sleepUntil(atNanos(50))), 100);
  EXPECT_EQ(toNanos(clock.sleepUntil(atNanos(200))), 207);
}

// Two threads with interleaved periodic deadlines: the log must be in time order, and identical
// over repeated runs.
std::vector<std::string> runTwoThreads() {
  SimulatedClock clock;
  std::mutex mu;
  std::vector<std::string> log;
  auto body = [&](const char* name, std::int64_t period, std::unique_ptr<Seat> seat) {
    seat->enter();
    for (int i = 1; i <= 50; ++i) {
      const TimePoint t = clock.sleepUntil(atNanos(i * period));
      std::lock_guard lock(mu);
      log.push_back(std::string(name) + "@" + std::to_string(toNanos(t)));
    }
  };
  auto sa = clock.reserveSeat();
  auto sb = clock.reserveSeat();
  std::thread a(body, "a", 30, std::move(sa));
  std::thread b(body, "b", 20, std::move(sb));
  a.join();
  b.join();
  return log;
}

TEST(SimulatedClock, ThreadsWakeInDeadlineOrderDeterministically) {
  const auto first = runTwoThreads();
  ASSERT_EQ(first.size(), 100u);
  std::int64_t last = 0;
  for (const auto& e : first) {
    const std::int64_t t = std::stoll(e.substr(2));
    EXPECT_GE(t, last) << e;
    last = t;
  }
  // Equal deadlines (60, 120...) go to the thread that began waiting first, every time.
  for (int run = 0; run < 5; ++run) EXPECT_EQ(runTwoThreads(), first);
}

TEST(SimulatedClock, TimeWaitsForARunningThread) {
  SimulatedClock clock;
  auto seat = clock.reserveSeat();
  std::atomic<bool> other_done{false};
  std::thread other([&, s = std::move(seat)]() mutable {
    s->enter();
    // While this thread "computes" (does not wait), the main thread's sleep cannot complete.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    other_done = true;
    clock.sleepUntil(atNanos(1000));
  });
  clock.sleepUntil(atNanos(10));
  EXPECT_TRUE(other_done.load());
  other.join();
}

TEST(SimulatedClock, SignalWakesAWaiterAtTheNotifiersTime) {
  SimulatedClock clock;
  auto signal = clock.makeSignal();
  // Both seats exist before either thread waits, so time cannot run ahead of the notifier.
  auto main_seat = clock.reserveSeat();
  auto seat = clock.reserveSeat();
  TimePoint woke{};
  bool notified = false;
  std::thread waiter([&, s = std::move(seat)]() mutable {
    s->enter();
    notified = signal->waitUntil(atNanos(1'000'000));
    woke = clock.now();
  });
  main_seat->enter();
  clock.sleepUntil(atNanos(500));
  signal->notify();
  clock.sleepUntil(atNanos(600));
  waiter.join();
  EXPECT_TRUE(notified);
  EXPECT_EQ(toNanos(woke), 500);
}

TEST(SimulatedClock, SignalTimesOut) {
  SimulatedClock clock;
  auto signal = clock.makeSignal();
  EXPECT_FALSE(signal->waitUntil(atNanos(42)));
  EXPECT_EQ(toNanos(clock.now()), 42);
  signal->notify();
  EXPECT_TRUE(signal->waitUntil(atNanos(100)));  // sticky: consumed without waiting
  EXPECT_EQ(toNanos(clock.now()), 42);
}

TEST(MonotonicClock, SleepsUntilAnAbsoluteDeadline) {
  MonotonicClock clock;
  const TimePoint start = clock.now();
  const TimePoint deadline = start + std::chrono::milliseconds(2);
  const TimePoint woke = clock.sleepUntil(deadline);
  EXPECT_GE(woke, deadline);
  auto signal = clock.makeSignal();
  signal->notify();
  EXPECT_TRUE(signal->waitUntil(clock.now() + std::chrono::milliseconds(100)));
  EXPECT_FALSE(signal->waitUntil(clock.now() + std::chrono::milliseconds(1)));
}

}  // namespace
}  // namespace procam::sched
