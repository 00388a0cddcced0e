// Slot plan -> DLPC350 pattern LUT: plane k for slot k, LEDs per slot, VSYNC on slot 0.
#include <gtest/gtest.h>

#include "drivers/dlpc350_sequence.hpp"
#include "tests/drivers/dlpc350_test_plans.hpp"

namespace procam::drivers::dlpc350 {
namespace {

using sched::SlotRole;

TEST(Dlpc350Sequence, HiddenPlanIsOneFrameOf24Entries) {
  const sched::SlotPlan plan = testing::hiddenPlan();
  ASSERT_GT(plan.frames.size(), 1u);
  auto seq = sequenceFromPlan(plan, 0, SequenceTiming{});
  ASSERT_TRUE(seq.has_value()) << seq.error();
  ASSERT_EQ(seq->entries.size(), 24u);
  EXPECT_EQ(seq->lut.entries_minus_1, 23);
  EXPECT_EQ(seq->lut.patterns_per_trig_out2_minus_1, 23);
  for (int k = 0; k < 24; ++k) {
    const PatternEntry& e = seq->entries[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.pattern, k);
    EXPECT_EQ(e.bit_depth, 1);
    EXPECT_FALSE(e.invert);  // complements arrive packed inverted by the renderer
    EXPECT_EQ(e.trigger, k == 0 ? EntryTrigger::InternalOrVsync : EntryTrigger::Continue);
    EXPECT_EQ(e.buffer_swap, k == 0);
    // Pattern/complement or white/black at slots 6 and 7 with all LEDs, display green elsewhere.
    EXPECT_EQ(e.leds, (k == 6 || k == 7) ? 7 : sched::kLedGreen) << "slot " << k;
  }
  // 16,666,667 ns / 24 = 694,444 ns: 694 us, exposure equal to the period.
  EXPECT_EQ(seq->period_us, 694u);
  EXPECT_EQ(seq->exposure_us, 694u);
  EXPECT_EQ(seq->trig_out1.rising, 187);
}

TEST(Dlpc350Sequence, ShorterExposureAndTriggerDelays) {
  SequenceTiming t;
  t.plane_exposure = sched::Nanos(400'000);
  t.trig_out1.rising_delay = sched::Nanos(2144);  // 20 steps
  t.trig_out1.invert = true;
  auto seq = sequenceFromPlan(testing::hiddenPlan(), 0, t);
  ASSERT_TRUE(seq.has_value()) << seq.error();
  EXPECT_EQ(seq->exposure_us, 400u);
  EXPECT_EQ(seq->trig_out1.rising, 207);
  EXPECT_EQ(seq->trig_out1.invert, 1);
}

TEST(Dlpc350Sequence, FramesThatDisagreeGetTheirOwnEntries) {
  sched::SlotPlan plan = testing::hiddenPlan();
  plan.frames.resize(2);
  plan.frames[1].projectors[0][3] = sched::Slot{SlotRole::Display, sched::kLedRed, 0};
  auto seq = sequenceFromPlan(plan, 0, SequenceTiming{});
  ASSERT_TRUE(seq.has_value()) << seq.error();
  ASSERT_EQ(seq->entries.size(), 48u);
  EXPECT_EQ(seq->lut.entries_minus_1, 47);
  EXPECT_EQ(seq->entries[3].leds, sched::kLedGreen);
  EXPECT_EQ(seq->entries[24 + 3].leds, sched::kLedRed);
  EXPECT_EQ(seq->entries[24].trigger, EntryTrigger::InternalOrVsync);
  EXPECT_EQ(seq->entries[24].pattern, 0);
}

TEST(Dlpc350Sequence, LongCycleThatDisagreesIsRefusedWithTheSlot) {
  sched::SlotPlan plan = testing::hiddenPlan();  // 6 frames: more than 128 / 24
  ASSERT_GT(plan.frames.size() * 24, kMaxLutEntries);
  plan.frames[5].projectors[0][3] = sched::Slot{SlotRole::Display, sched::kLedBlue, 0};
  auto seq = sequenceFromPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(seq.has_value());
  EXPECT_NE(seq.error().find("slot 3"), std::string::npos) << seq.error();
  EXPECT_NE(seq.error().find("frame 5"), std::string::npos) << seq.error();
}

TEST(Dlpc350Sequence, RefusesWrongProjectorAndSlotCount) {
  sched::SlotPlan plan = testing::hiddenPlan();
  EXPECT_FALSE(sequenceFromPlan(plan, 1, SequenceTiming{}).has_value());
  plan.slots_per_frame = 16;
  EXPECT_FALSE(sequenceFromPlan(plan, 0, SequenceTiming{}).has_value());
}

}  // namespace
}  // namespace procam::drivers::dlpc350
