#include <gtest/gtest.h>

#include <thread>

#include "sched/latency_histogram.hpp"
#include "sched/run_time_histogram.hpp"
#include "sched/spsc_ring.hpp"

namespace procam::sched {
namespace {

TEST(LatencyHistogram, SummaryFiguresInMicroseconds) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(std::chrono::microseconds(i));
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_DOUBLE_EQ(h.minUs(), 1);
  EXPECT_DOUBLE_EQ(h.maxUs(), 1000);
  EXPECT_NEAR(h.averageUs(), 500.5, 1e-9);
  EXPECT_NEAR(h.percentileUs(0.99), 991, 1.0);
  EXPECT_NEAR(h.percentileUs(0.999), 1000, 1.0);
  EXPECT_NE(h.cyclictestText().find("000010 000001"), std::string::npos);
}

TEST(LatencyHistogram, OverflowAndMerge) {
  LatencyHistogram a, b;
  a.add(std::chrono::milliseconds(50));  // beyond the 20 ms of buckets
  b.add(Nanos(500));
  a.merge(b);
  EXPECT_EQ(a.count(), 2u);
  EXPECT_EQ(a.overflow(), 1u);
  EXPECT_DOUBLE_EQ(a.maxUs(), 50000);
  EXPECT_DOUBLE_EQ(a.minUs(), 0.5);
}

// Runs from 1 ms to 100 ms, one each: the percentiles within the buckets' 2.3 %, the maximum
// exact, and a second histogram merged in counts twice.
TEST(RunTimeHistogram, PercentilesWithinTwoPercentFromMicrosecondsToSeconds) {
  RunTimeHistogram h;
  EXPECT_EQ(h.percentileUs(0.99), 0.0);
  for (int ms = 1; ms <= 100; ++ms) h.add(std::chrono::milliseconds(ms));
  EXPECT_EQ(h.count(), 100u);
  EXPECT_NEAR(h.percentileUs(0.5), 50'000, 50'000 * 0.024);
  EXPECT_NEAR(h.percentileUs(0.99), 99'000, 99'000 * 0.024);
  EXPECT_EQ(h.percentileUs(1.0), 100'000);
  EXPECT_EQ(h.maxUs(), 100'000);
  h.add(Nanos(300));               // under a microsecond
  h.add(std::chrono::seconds(2));  // a long render
  EXPECT_LE(h.percentileUs(0.0), 1.0);
  EXPECT_EQ(h.maxUs(), 2e6);
  RunTimeHistogram twice = h;
  twice.merge(h);
  EXPECT_EQ(twice.count(), 2 * h.count());
  EXPECT_EQ(twice.percentileUs(0.5), h.percentileUs(0.5));
}

TEST(SpscRing, DropsWhenFullAndKeepsOrder) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 6; ++i) ring.push(i);
  EXPECT_EQ(ring.dropped(), 2u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ring.pop().value(), i);
  EXPECT_FALSE(ring.pop().has_value());
}

TEST(SpscRing, ProducerAndConsumerOnTwoThreads) {
  SpscRing<std::uint64_t, 1024> ring;
  constexpr std::uint64_t kCount = 200'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;)
      if (ring.push(i)) ++i;
  });
  std::uint64_t expected = 0;
  while (expected < kCount) {
    if (auto v = ring.pop()) {
      ASSERT_EQ(*v, expected++);
    }
  }
  producer.join();
}

}  // namespace
}  // namespace procam::sched
