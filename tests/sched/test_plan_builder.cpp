// The plan builder's plans are well formed and pass the validator on a realistic unit.
#include <gtest/gtest.h>

#include <map>

#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

using test::request;
using test::testUnit;

std::string listViolations(const std::vector<Violation>& v) {
  std::string s;
  for (const auto& x : v) s += x.describe() + "\n";
  return s;
}

TEST(PlanBuilder, DisplayOnlyUsesEverySlotForDisplay) {
  auto plan = buildPlan(request(PlanKind::DisplayOnly), testUnit());
  ASSERT_TRUE(plan.has_value()) << plan.error();
  ASSERT_EQ(plan->frames.size(), 1u);
  for (const auto& s : plan->frames[0].projectors[0]) EXPECT_EQ(s.role, SlotRole::Display);
  EXPECT_TRUE(plan->frames[0].triggers.empty());
  EXPECT_DOUBLE_EQ(summarize(*plan, 60).display_light_fraction, 1.0);
  EXPECT_TRUE(validatePlan(*plan, testUnit()).empty());
}

TEST(PlanBuilder, Hidden1998OnePairPerFrameAndOneCapturePerCamera) {
  const auto unit = testUnit(1, 2);
  auto plan = buildPlan(request(PlanKind::Hidden1998, 10), unit);
  ASSERT_TRUE(plan.has_value()) << plan.error();
  EXPECT_EQ(plan->frames.size(), 12u);  // white, black, 10 patterns
  EXPECT_TRUE(plan->imperceptible);
  for (const auto& f : plan->frames) {
    EXPECT_EQ(f.triggers.size(), 2u);  // one per camera
    int display = 0;
    for (const auto& s : f.projectors[0]) display += s.role == SlotRole::Display;
    EXPECT_EQ(display, 22);
  }
  const auto sum = summarize(*plan, 60);
  EXPECT_NEAR(sum.display_light_fraction, 22.0 / 24, 1e-12);
  EXPECT_NEAR(sum.captures_per_second[0], 60, 1e-9);
  EXPECT_NEAR(sum.code_sets_per_second, 5, 1e-9);
  EXPECT_TRUE(validatePlan(*plan, unit).empty()) << listViolations(validatePlan(*plan, unit));
}

TEST(PlanBuilder, HiddenPlanTakesProjectorsInTurnWithOthersDark) {
  const auto unit = testUnit(3, 1);
  auto plan = buildPlan(request(PlanKind::Hidden1998, 4), unit);
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->frames.size(), 3u * 6u);
  for (const auto& f : plan->frames) {
    for (const auto& t : f.triggers) {
      for (int q = 0; q < 3; ++q) {
        if (q == t.projector) continue;
        EXPECT_EQ(f.projectors[static_cast<std::size_t>(q)][static_cast<std::size_t>(t.slot)].role,
                  SlotRole::Dark);
      }
    }
  }
  EXPECT_TRUE(validatePlan(*plan, unit).empty()) << listViolations(validatePlan(*plan, unit));
}

TEST(PlanBuilder, FastScanFillsMostSlotsWithPairs) {
  auto unit = testUnit();
  unit.cameras[0].max_fps = 1440;
  unit.cameras[0].readout = std::chrono::microseconds(0);
  unit.cameras[0].exposure = std::chrono::microseconds(500);
  auto plan = buildPlan(request(PlanKind::FastScan, 20), unit);
  ASSERT_TRUE(plan.has_value()) << plan.error();
  // 2 references + 20 pairs = 42 capture planes, 20 capture slots a frame: 3 frames.
  EXPECT_EQ(plan->frames.size(), 3u);
  EXPECT_EQ(plan->frames[0].triggers.size(), 20u);
  const auto sum = summarize(*plan, 60);
  EXPECT_NEAR(sum.captures_per_second[0], 42.0 * 20, 1e-9);
  EXPECT_TRUE(validatePlan(*plan, unit).empty()) << listViolations(validatePlan(*plan, unit));
}

TEST(PlanBuilder, CalibrationShowsEachPlaneForAWholeFrame) {
  const auto unit = testUnit();
  auto plan = buildPlan(request(PlanKind::Calibration, 20), unit);
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->frames.size(), 42u);
  EXPECT_FALSE(plan->imperceptible);
  const auto& f = plan->frames[2];  // the first pattern
  for (const auto& s : f.projectors[0]) {
    EXPECT_EQ(s.role, SlotRole::Pattern);
    EXPECT_EQ(s.index, 0);
  }
  EXPECT_TRUE(validatePlan(*plan, unit).empty()) << listViolations(validatePlan(*plan, unit));
}

TEST(PlanBuilder, ColourDisplayAssignsLedsInTurn) {
  auto r = request(PlanKind::DisplayOnly);
  r.display_leds = "rgb";
  auto plan = buildPlan(r, testUnit());
  ASSERT_TRUE(plan.has_value());
  std::map<int, int> per_led;
  for (const auto& s : plan->frames[0].projectors[0]) {
    EXPECT_EQ(s.index, per_led[s.leds]++);
  }
  EXPECT_EQ(per_led[kLedRed], 8);
  EXPECT_EQ(per_led[kLedGreen], 8);
  EXPECT_EQ(per_led[kLedBlue], 8);
}

TEST(PlanBuilder, BadRequestsAreExplained) {
  auto r = request(PlanKind::DisplayOnly);
  r.display_leds = "rgx";
  EXPECT_NE(buildPlan(r, testUnit()).error().find("display_leds"), std::string::npos);
  auto h = request(PlanKind::Hidden1998);
  h.pair_slot = 23;
  EXPECT_NE(buildPlan(h, testUnit()).error().find("pair_slot 23"), std::string::npos);
  EXPECT_NE(buildPlan(request(PlanKind::Hidden1998, 0), testUnit()).error().find("code_patterns"),
            std::string::npos);
  EXPECT_NE(buildPlan(request(PlanKind::Hidden1998), testUnit(1, 0)).error().find("camera"),
            std::string::npos);
  EXPECT_FALSE(parsePlanKind("nope", {}).has_value());
  EXPECT_EQ(parsePlanKind("fast", {})->kind, PlanKind::FastScan);
}

}  // namespace
}  // namespace procam::sched
