#include "sched/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>
#include <semaphore>

namespace procam::sched {
namespace {

timespec toTimespec(TimePoint t) {
  const std::int64_t ns = toNanos(t);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

// std::binary_semaphore waits on steady_clock, which libstdc++ implements on CLOCK_MONOTONIC:
// the same time base as TimePoint here. Release never blocks, so the real-time thread may notify.
class MonotonicSignal final : public Signal {
 public:
  void notify() override { sem_.release(); }
  bool waitUntil(TimePoint deadline) override {
    const auto abs = std::chrono::steady_clock::time_point(deadline.time_since_epoch());
    return sem_.try_acquire_until(abs);
  }
  void wait() override { sem_.acquire(); }

 private:
  std::binary_semaphore sem_{0};
};

class NoSeat final : public Seat {
 public:
  void enter() override {}
};

}  // namespace

TimePoint MonotonicClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return atNanos(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

TimePoint MonotonicClock::sleepUntil(TimePoint deadline) {
  const timespec ts = toTimespec(deadline);
  // Absolute sleeps resume correctly after a signal: retry with the same deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  return now();
}

std::unique_ptr<Signal> MonotonicClock::makeSignal() {
  return std::make_unique<MonotonicSignal>();
}

std::unique_ptr<Seat> MonotonicClock::reserveSeat(WakeLatency*) {
  return std::make_unique<NoSeat>();
}

}  // namespace procam::sched
