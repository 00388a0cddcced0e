// I10: after start-up, the real-time loop (and, with no-op tasks, the worker) allocates nothing.
// This binary replaces the global allocation functions to count every allocation while a window
// of frames runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sched/executive.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

// AddressSanitizer replaces the allocation functions itself; counting through our own
// replacements there would fight it (and it reports every mix as a mismatch). The sanitizer
// build therefore skips this test; every other build runs it.
#if !defined(__SANITIZE_ADDRESS__)
#define PROCAM_COUNT_ALLOCATIONS 1
// The replacements pair malloc with free on purpose; GCC cannot see that new is malloc here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

namespace procam::sched {
namespace {

TEST(NoAllocation, RealtimeLoopAllocatesNothingAfterStart) {
#if !defined(PROCAM_COUNT_ALLOCATIONS)
  GTEST_SKIP() << "allocation counting needs the plain allocator (not AddressSanitizer's)";
#endif
  SimulatedClock clock;
  RecordingTriggerSink sink(1 << 16);
  ExecutiveConfig cfg;
  cfg.unit = test::testUnit(1, 2);
  cfg.plan = buildPlan(test::request(PlanKind::Hidden1998, 10), cfg.unit).value();
  RandomWakeLatency latency(3, std::chrono::microseconds(5), std::chrono::microseconds(40),
                            std::chrono::milliseconds(30));  // includes late and skipped frames
  cfg.injected_latency = &latency;
  Executive exec(clock, cfg, &sink);
  // The counting window opens at frame 50 and closes at frame 1950, both from the real-time
  // thread's own hand-off task.
  ASSERT_TRUE(exec.bind("present", [](const TaskContext& ctx) {
    if (ctx.frame == 50) g_counting = true;
    if (ctx.frame == 1950) g_counting = false;
  }));
  exec.run(2000);
  g_counting = false;
  EXPECT_GT(sink.events().size(), 3000u);
  EXPECT_EQ(g_allocations.load(), 0u);
}

}  // namespace
}  // namespace procam::sched
