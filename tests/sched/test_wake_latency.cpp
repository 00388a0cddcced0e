#include <gtest/gtest.h>

#include "sched/wake_latency.hpp"

namespace procam::sched {
namespace {

TEST(WakeLatency, SeededRandomRepeatsAndStaysInRange) {
  RandomWakeLatency a(7, Nanos(1000), Nanos(5000), Nanos(100'000));
  RandomWakeLatency b(7, Nanos(1000), Nanos(5000), Nanos(100'000));
  RandomWakeLatency c(8, Nanos(1000), Nanos(5000), Nanos(100'000));
  bool differs = false;
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const Nanos x = a.next();
    EXPECT_EQ(x, b.next());
    differs |= x != c.next();
    EXPECT_GE(x.count(), 1000);
    EXPECT_LE(x.count(), 100'000);
    sum += static_cast<double>(x.count());
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / 10000, 6000, 300);  // base + mean of the exponential tail
}

TEST(WakeLatency, CyclictestHistogramIsSampledByItsCounts) {
  const std::string text =
      "# Histogram\n"
      "000000 000000\t000000\n"
      "000010 000300\t000100\n"
      "000050 000100\t000000\n"
      "# Total: 000000500 000000100\n"
      "# Min Latencies: 00010 00010\n";
  auto h = HistogramWakeLatency::fromText(text, "hist.txt", 1);
  ASSERT_TRUE(h.has_value()) << h.error();
  EXPECT_EQ(h->totalCount(), 500u);
  int tens = 0, fifties = 0;
  for (int i = 0; i < 5000; ++i) {
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(h->next()).count();
    ASSERT_TRUE(us == 10 || us == 50) << us;
    (us == 10 ? tens : fifties)++;
  }
  EXPECT_NEAR(tens / 5000.0, 0.8, 0.03);
}

TEST(WakeLatency, BadHistogramsAreNamedErrors) {
  auto empty = HistogramWakeLatency::fromText("# nothing\n", "h.txt", 1);
  ASSERT_FALSE(empty.has_value());
  EXPECT_NE(empty.error().find("h.txt"), std::string::npos);
  auto bad = HistogramWakeLatency::fromText("000001 12\nabc 3\n", "h.txt", 1);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("h.txt:2"), std::string::npos) << bad.error();
  auto order = HistogramWakeLatency::fromText("000005 1\n000002 1\n", "h.txt", 1);
  ASSERT_FALSE(order.has_value());
  EXPECT_NE(order.error().find("increasing"), std::string::npos);
}

}  // namespace
}  // namespace procam::sched
