// I1: the slot grid is exact integer arithmetic from the epoch, so it never drifts.
#include <gtest/gtest.h>

#include "sched/frame_grid.hpp"

namespace procam::sched {
namespace {

TEST(FrameGrid, SixtyHertzPeriodIsRoundedOnce) {
  EXPECT_EQ(framePeriodForRate(60).count(), 16'666'667);
  EXPECT_EQ(framePeriodForRate(50).count(), 20'000'000);
  EXPECT_EQ(framePeriodForRate(120).count(), 8'333'333);
}

TEST(FrameGrid, SlotStartsFollowTheFormulaExactly) {
  const FrameGrid g(atNanos(1'000), Nanos(16'666'667), 24);
  for (std::int64_t f : {0LL, 1LL, 59LL, 12345LL}) {
    for (int k = 0; k < 24; ++k) {
      const std::int64_t expected = 1'000 + f * 16'666'667 + (k * 16'666'667LL) / 24;
      EXPECT_EQ(toNanos(g.slotStart(f, k)), expected) << "frame " << f << " slot " << k;
    }
  }
}

TEST(FrameGrid, NoDriftOverTenMillionFrames) {
  const FrameGrid g(atNanos(0), framePeriodForRate(60), 24);
  const std::int64_t f = 10'000'000;
  EXPECT_EQ(toNanos(g.frameStart(f)), f * 16'666'667);
  // The last slot of each frame ends exactly where the next frame starts.
  EXPECT_EQ(g.slotStart(f, 23) + g.slotDuration(23), g.frameStart(f + 1));
  Nanos sum{0};
  for (int k = 0; k < 24; ++k) sum += g.slotDuration(k);
  EXPECT_EQ(sum, g.period());
}

TEST(FrameGrid, SlotLengthsDifferByAtMostOneNanosecond) {
  const FrameGrid g(atNanos(0), framePeriodForRate(60), 24);
  Nanos lo = g.slotDuration(0), hi = lo;
  for (int k = 0; k < 24; ++k) {
    lo = std::min(lo, g.slotDuration(k));
    hi = std::max(hi, g.slotDuration(k));
  }
  EXPECT_LE((hi - lo).count(), 1);
  EXPECT_EQ(lo.count(), 694'444);
}

TEST(FrameGrid, OtherRatesAndSlotCounts) {
  const FrameGrid g(atNanos(0), framePeriodForRate(120), 8);
  EXPECT_EQ(toNanos(g.slotStart(3, 5)), 3 * 8'333'333 + (5 * 8'333'333LL) / 8);
}

TEST(FrameGrid, FrameAtIsTheInverseWithFloor) {
  const FrameGrid g(atNanos(100), Nanos(1000), 24);
  EXPECT_EQ(g.frameAt(atNanos(100)), 0);
  EXPECT_EQ(g.frameAt(atNanos(1099)), 0);
  EXPECT_EQ(g.frameAt(atNanos(1100)), 1);
  EXPECT_EQ(g.frameAt(atNanos(99)), -1);
}

TEST(FrameGrid, ReanchorKeepsFrameNumbers) {
  FrameGrid g(atNanos(0), Nanos(1000), 4);
  g.reanchor(10, atNanos(10'050), Nanos(1001));
  EXPECT_EQ(toNanos(g.frameStart(10)), 10'050);
  EXPECT_EQ(toNanos(g.frameStart(12)), 12'052);
  EXPECT_EQ(g.frameAt(atNanos(12'052)), 12);
}

}  // namespace
}  // namespace procam::sched
