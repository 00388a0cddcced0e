// sched::keepHeapResident (realtime.hpp): once the heap holds a large buffer, freeing it and
// allocating it again faults no fresh pages in. In its own test program: the setting is the
// process's.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>

#include "sched/realtime.hpp"

namespace procam::sched {
namespace {

long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

// Allocates, writes every page and frees `bytes`; returns the minor faults that took.
long faultsToUse(std::size_t bytes) {
  const long before = minorFaults();
  auto* p = static_cast<volatile char*>(std::malloc(bytes));
  if (p == nullptr) return -1;
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 1;
  std::free(const_cast<char*>(p));
  return minorFaults() - before;
}

TEST(HeapResident, AFreedBufferComesBackWithoutFaults) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the sanitizer's allocator is not glibc's";
#endif
  ASSERT_TRUE(keepHeapResident());
  constexpr std::size_t kBytes = 8u << 20;  // 2,048 pages: glibc would map and unmap it
  const long first = faultsToUse(kBytes);
  EXPECT_GT(first, 1000) << "the first use faults its pages in";
  for (int i = 0; i < 3; ++i) EXPECT_LT(faultsToUse(kBytes), 20) << "use " << i + 2;
}

}  // namespace
}  // namespace procam::sched
