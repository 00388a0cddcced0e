#pragma once
// Time in procam: integer nanoseconds everywhere (DESIGN.md). A TimePoint belongs to the unit's one
// clock (CLOCK_MONOTONIC on hardware, the lockstep clock in simulation); it is a distinct type so
// that it cannot be mixed with std::chrono::steady_clock values by accident.
#include <chrono>
#include <cstdint>

namespace procam::sched {

using Nanos = std::chrono::nanoseconds;

// Tag type for the unit clock's time points (it has no now(): time comes from a Clock object).
struct UnitClockTag {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = Nanos;
  using time_point = std::chrono::time_point<UnitClockTag, Nanos>;
  static constexpr bool is_steady = true;
};

using TimePoint = UnitClockTag::time_point;

constexpr TimePoint atNanos(std::int64_t ns) {
  return TimePoint(Nanos(ns));
}
constexpr std::int64_t toNanos(TimePoint t) {
  return t.time_since_epoch().count();
}
constexpr double toMicros(Nanos d) {
  return static_cast<double>(d.count()) / 1000.0;
}

}  // namespace procam::sched
