// I10: after start-up, the real-time loop (and, with no-op tasks, the worker) allocates nothing,
// on its ordinary path and on the paths taken when a wake is late: a trigger fired past its
// slack and frames skipped after a stall.
//
// This binary interposes every allocation function it can reach: the C++ operators (plain,
// array, aligned, nothrow) are replaced, and malloc, calloc, realloc, reallocarray,
// aligned_alloc, posix_memalign, memalign, valloc and pvalloc are defined here, so the dynamic
// linker binds the libraries' calls (libstdc++'s own operator new included) to these and they
// forward to glibc's __libc_* entry points. Frees are counted too: a free in the window means
// the loop handed memory back, which takes the allocator's locks just the same.
#include <gtest/gtest.h>
#include <malloc.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "sched/executive.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace {

enum Fn : int {
  kNew,
  kNewArray,
  kNewAligned,
  kNewArrayAligned,
  kDelete,
  kDeleteArray,
  kDeleteAligned,
  kDeleteArrayAligned,
  kMalloc,
  kCalloc,
  kRealloc,
  kReallocArray,
  kAlignedAlloc,
  kPosixMemalign,
  kMemalign,
  kValloc,
  kPvalloc,
  kFree,
  kFnCount
};

constexpr const char* kFnName[kFnCount] = {"operator new",
                                           "operator new[]",
                                           "aligned operator new",
                                           "aligned operator new[]",
                                           "operator delete",
                                           "operator delete[]",
                                           "aligned operator delete",
                                           "aligned operator delete[]",
                                           "malloc",
                                           "calloc",
                                           "realloc",
                                           "reallocarray",
                                           "aligned_alloc",
                                           "posix_memalign",
                                           "memalign",
                                           "valloc",
                                           "pvalloc",
                                           "free"};

std::atomic<bool> g_counting{false};
std::array<std::atomic<std::uint64_t>, kFnCount> g_calls{};

[[maybe_unused]] void count(Fn f) {
  if (g_counting.load(std::memory_order_relaxed))
    g_calls[static_cast<std::size_t>(f)].fetch_add(1, std::memory_order_relaxed);
}

[[maybe_unused]] std::uint64_t total() {
  std::uint64_t n = 0;
  for (const auto& c : g_calls) n += c.load();
  return n;
}

}  // namespace

// AddressSanitizer interposes the allocation functions itself; ours would fight it (and it
// reports every mix as a mismatch). The sanitizer build therefore skips these tests; every
// other build runs them.
#if !defined(__SANITIZE_ADDRESS__)
#define PROCAM_COUNT_ALLOCATIONS 1

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  count(kMalloc);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  count(kCalloc);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  count(kRealloc);
  return __libc_realloc(p, n);
}
void* reallocarray(void* p, std::size_t n, std::size_t size) noexcept {
  count(kReallocArray);
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  return __libc_realloc(p, bytes);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  count(kAlignedAlloc);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  count(kPosixMemalign);
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  count(kMemalign);
  return __libc_memalign(alignment, n);
}
void* valloc(std::size_t n) noexcept {
  count(kValloc);
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  count(kPvalloc);
  return __libc_pvalloc(n);
}
void free(void* p) noexcept {
  if (p != nullptr) count(kFree);
  __libc_free(p);
}
}  // extern "C"

namespace {

// The operators go to glibc directly, not through malloc above, so each call counts once, under
// its own name.
void* allocate(Fn f, std::size_t n) {
  count(f);
  return __libc_malloc(n ? n : 1);
}
void* allocateAligned(Fn f, std::size_t n, std::align_val_t a) {
  count(f);
  return __libc_memalign(static_cast<std::size_t>(a), n ? n : 1);
}
void release(Fn f, void* p) {
  if (p == nullptr) return;
  count(f);
  __libc_free(p);
}

}  // namespace

void* operator new(std::size_t n) {
  if (void* p = allocate(kNew, n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = allocate(kNewArray, n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return allocate(kNew, n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return allocate(kNewArray, n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = allocateAligned(kNewAligned, n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = allocateAligned(kNewArrayAligned, n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocateAligned(kNewAligned, n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocateAligned(kNewArrayAligned, n, a);
}
void operator delete(void* p) noexcept {
  release(kDelete, p);
}
void operator delete[](void* p) noexcept {
  release(kDeleteArray, p);
}
void operator delete(void* p, std::size_t) noexcept {
  release(kDelete, p);
}
void operator delete[](void* p, std::size_t) noexcept {
  release(kDeleteArray, p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  release(kDelete, p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  release(kDeleteArray, p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  release(kDeleteAligned, p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  release(kDeleteArrayAligned, p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  release(kDeleteAligned, p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  release(kDeleteArrayAligned, p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  release(kDeleteAligned, p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  release(kDeleteArrayAligned, p);
}
#endif

namespace procam::sched {
namespace {

[[maybe_unused]] void resetCounts() {
  for (auto& c : g_calls) c.store(0);
}

// Keeps a pointer alive in the optimiser's eyes: a new/delete or malloc/free pair it can see
// whole may otherwise be removed, and the self-check below would count nothing.
[[maybe_unused]] void escape(void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

// Each function, called once inside a window, must move its own counter by one and no other:
// proof that the interposition reaches it in this build (a libc or libstdc++ that bypasses a
// replacement would leave the loop's zero below meaningless).
TEST(NoAllocation, EveryAllocationFunctionIsCounted) {
#if !defined(PROCAM_COUNT_ALLOCATIONS)
  GTEST_SKIP() << "allocation counting needs the plain allocator (not AddressSanitizer's)";
#else
  struct alignas(64) Wide {
    char bytes[64];
  };
  auto once = [](Fn f, auto&& call) {
    resetCounts();
    g_counting = true;
    call();
    g_counting = false;
    EXPECT_EQ(g_calls[static_cast<std::size_t>(f)].load(), 1u) << kFnName[f];
    EXPECT_EQ(total(), 1u) << kFnName[f] << " also counted under another name";
  };
  // Each pointer is made outside the window it is released in, so each window sees one call.
  void* p = nullptr;
  once(kNew, [&] { escape(p = ::operator new(24)); });
  once(kDelete, [&] { ::operator delete(p); });
  once(kNewArray, [&] { escape(p = new char[24]); });
  once(kDeleteArray, [&] { delete[] static_cast<char*>(p); });
  Wide* w = nullptr;
  once(kNewAligned, [&] { escape(w = new Wide); });
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w) % 64, 0u);
  once(kDeleteAligned, [&] { delete w; });
  once(kNewArrayAligned, [&] { escape(w = new Wide[3]); });
  once(kDeleteArrayAligned, [&] { delete[] w; });
  once(kNew, [&] { escape(p = ::operator new(24, std::nothrow)); });
  once(kDelete, [&] { ::operator delete(p, 24); });
  once(kMalloc, [&] { escape(p = std::malloc(24)); });
  once(kRealloc, [&] { escape(p = std::realloc(p, 4096)); });
  once(kReallocArray, [&] { escape(p = reallocarray(p, 16, 512)); });
  once(kFree, [&] { std::free(p); });
  once(kCalloc, [&] { escape(p = std::calloc(3, 8)); });
  std::free(p);
  once(kAlignedAlloc, [&] { escape(p = std::aligned_alloc(64, 128)); });
  std::free(p);
  once(kPosixMemalign, [&] { EXPECT_EQ(posix_memalign(&p, 64, 128), 0); });
  escape(p);
  std::free(p);
  once(kMemalign, [&] { escape(p = memalign(64, 128)); });
  std::free(p);
  once(kValloc, [&] { escape(p = valloc(128)); });
  std::free(p);
  once(kPvalloc, [&] { escape(p = pvalloc(128)); });
  std::free(p);
  // libstdc++'s containers reach the replaced operator new.
  once(kNew, [&] {
    std::vector<int> v(100);
    escape(v.data());
    g_counting = false;
  });
#endif
}

// Wake latency with scripted stalls over a seeded random base (5 us + an exponential tail of
// 10 us mean): every 61st draw 20 ms, longer than a frame (on a frame start's wait the frame is
// over when the thread wakes and is skipped; on a trigger's wait that trigger and the next
// frame's fire late), and 29 draws after each stall one of 150 us (beyond the 66 us trigger
// slack: a late, invalid trigger, the frame kept). Allocation-free itself.
class StallingLatency final : public WakeLatency {
 public:
  Nanos next() override {
    const std::uint64_t i = draws_++ % 61;
    const Nanos base = random_.next();
    if (i == 0) return std::chrono::milliseconds(20);
    if (i == 29) return std::chrono::microseconds(150);
    return base;
  }

 private:
  RandomWakeLatency random_{3, std::chrono::microseconds(5), std::chrono::microseconds(10),
                            std::chrono::milliseconds(1)};
  std::uint64_t draws_ = 1;  // the first stall comes 60 draws in, after start-up
};

// What the real-time thread saw while the window was open, written by it alone.
struct Window {
  std::int64_t opened_at = -1, closed_at = -1;
  std::int64_t last_frame = -1;
  std::int64_t present_runs = 0;    // frames the loop processed inside the window
  std::int64_t frames_skipped = 0;  // gaps in the frames the hand-off task saw
};
Window g_window;

TEST(NoAllocation, RealtimeLoopAllocatesNothingAfterStartIncludingLateAndSkippedFrames) {
#if !defined(PROCAM_COUNT_ALLOCATIONS)
  GTEST_SKIP() << "allocation counting needs the plain allocator (not AddressSanitizer's)";
#else
  constexpr std::int64_t kOpen = 50, kClose = 1950, kFrames = 2000;
  SimulatedClock clock;
  RecordingTriggerSink sink(1 << 16);
  ExecutiveConfig cfg;
  cfg.unit = test::testUnit(1, 2);
  cfg.plan = buildPlan(test::request(PlanKind::Hidden1998, 10), cfg.unit).value();
  StallingLatency latency;
  cfg.injected_latency = &latency;
  Executive exec(clock, cfg, &sink);
  resetCounts();
  g_window = {};
  // The window opens and closes on the real-time thread's own hand-off task; ">=" because the
  // frame it is due at may be one of the skipped ones.
  ASSERT_TRUE(exec.bind("present", [](const TaskContext& ctx) {
    Window& w = g_window;
    if (w.opened_at < 0 && ctx.frame >= kOpen) {
      w.opened_at = ctx.frame;
      g_counting = true;
    } else if (w.opened_at >= 0 && w.closed_at < 0) {
      w.frames_skipped += ctx.frame - w.last_frame - 1;
      if (ctx.frame >= kClose) {
        w.closed_at = ctx.frame;
        g_counting = false;
      } else {
        ++w.present_runs;
      }
    }
    w.last_frame = ctx.frame;
  }));
  exec.run(kFrames);
  g_counting = false;
  const std::uint64_t in_window = total();

  // The window really opened and closed, and the loop ran through it: each frame between the
  // two is either one the hand-off task ran in, or one the executive skipped.
  const Window w = g_window;
  ASSERT_GE(w.opened_at, kOpen);
  ASSERT_GE(w.closed_at, kClose);
  EXPECT_LT(w.closed_at, kFrames);
  EXPECT_EQ(w.present_runs + w.frames_skipped, w.closed_at - w.opened_at - 1);
  EXPECT_GT(w.present_runs, 1700);

  // The late paths ran inside the window: frames skipped (with their triggers) and triggers
  // fired past their slack.
  const ExecutiveStats s = exec.stats();
  EXPECT_GE(w.frames_skipped, 20);
  EXPECT_GE(s.frames_skipped, w.frames_skipped);
  EXPECT_EQ(s.invalid_skipped, 2u * static_cast<std::uint64_t>(s.frames_skipped));
  std::uint64_t late_in_window = 0;
  for (const auto& ev : sink.events())
    if (!ev.valid && ev.frame > w.opened_at && ev.frame < w.closed_at) ++late_in_window;
  EXPECT_GE(late_in_window, 20u);
  EXPECT_LE(late_in_window, s.invalid_late);
  EXPECT_EQ(sink.overflow(), 0u);
  std::printf("window frames %lld-%lld: %lld processed, %lld skipped, %llu late triggers\n",
              static_cast<long long>(w.opened_at), static_cast<long long>(w.closed_at),
              static_cast<long long>(w.present_runs), static_cast<long long>(w.frames_skipped),
              static_cast<unsigned long long>(late_in_window));

  for (int f = 0; f < kFnCount; ++f)
    EXPECT_EQ(g_calls[static_cast<std::size_t>(f)].load(), 0u) << kFnName[f] << " in the window";
  EXPECT_EQ(in_window, 0u);
#endif
}

}  // namespace
}  // namespace procam::sched
