// One simulated hour of the simulated unit with captures off: the executive, GPIO triggers, V4L2
// buffers, frame matching, presenting and the frame lock, as sixty one-minute runs (so the
// executive is built sixty times and the plan's cycle continues across runs), with memory steady
// after the first minute. Prints the wall and CPU time it took (no timed assertion).
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "firmware_host/sim_unit/sim_unit.hpp"

namespace procam::unit {
namespace {

std::filesystem::path root() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}

double cpuSeconds(const rusage& r) {
  return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
         static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec) * 1e-6;
}

TEST(SimUnitLong, OneHourRunsWithSteadyMemory) {
  SimUnitOptions opt;
  opt.captures = false;
  auto made = SimUnit::create((root() / "hw/units/default.yaml").string(),
                              (root() / "hw/installations/office1998.yaml").string(), opt);
  ASSERT_TRUE(made) << made.error();
  SimUnit& u = **made;
  constexpr std::int64_t kMinute = 3600, kMinutes = 60;
  std::int64_t last_valid = -1;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid) last_valid = c.frame;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(u.run(kMinute, hooks));
  rusage warm{};
  getrusage(RUSAGE_SELF, &warm);
  for (std::int64_t m = 1; m < kMinutes; ++m) {
    auto r = u.run(kMinute, hooks);
    ASSERT_TRUE(r) << "minute " << m << ": " << r.error();
  }
  rusage end{};
  getrusage(RUSAGE_SELF, &end);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const UnitStats s = u.stats();
  constexpr std::int64_t kHour = kMinute * kMinutes;
  EXPECT_EQ(s.frames, kHour);
  EXPECT_EQ(s.runs, kMinutes);
  EXPECT_EQ(s.triggers, static_cast<std::uint64_t>(kHour) * 2);
  EXPECT_EQ(s.triggers_late, 0u);
  EXPECT_EQ(s.frames_skipped, 0);
  EXPECT_EQ(s.missed_triggers, 0u);
  EXPECT_EQ(s.captures, s.triggers);
  EXPECT_EQ(s.invalid_late + s.invalid_unmatched, 0u);
  // Each run's lock warms up again: at most 20 frames of each camera untrusted per run.
  EXPECT_LE(s.invalid_unlocked, static_cast<std::uint64_t>(kMinutes) * 2 * 20);
  EXPECT_EQ(s.presents, static_cast<std::uint64_t>(kHour) * u.unit().projectors.size());
  EXPECT_EQ(s.present_repeats, 0u);
  EXPECT_EQ(s.last_run.lock_state, sched::LockState::Locked);
  EXPECT_EQ(last_valid, kHour - 1);
  const long growth_kib = end.ru_maxrss - warm.ru_maxrss;
  EXPECT_LT(growth_kib, 8 * 1024) << "max RSS grew by " << growth_kib << " KiB";
  std::printf(
      "one simulated hour (%lld frames): %.1f s wall, %.1f s CPU; max RSS %ld KiB, %ld KiB "
      "growth after the first minute\n",
      static_cast<long long>(kHour), wall, cpuSeconds(end), end.ru_maxrss, growth_kib);
}

}  // namespace
}  // namespace procam::unit
