// Every rule I1-I7 rejects the plan that breaks it, under its own name, with the numbers; and all
// violations of a plan come out together.
#include <gtest/gtest.h>

#include <algorithm>

#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

using std::chrono::microseconds;
using test::request;
using test::testUnit;

int count(const std::vector<Violation>& v, const std::string& rule) {
  return static_cast<int>(
      std::count_if(v.begin(), v.end(), [&](auto& x) { return x.rule == rule; }));
}

bool mentions(const std::vector<Violation>& v, const std::string& rule, const std::string& text) {
  return std::any_of(v.begin(), v.end(), [&](auto& x) {
    return x.rule == rule && x.describe().find(text) != std::string::npos;
  });
}

SlotPlan hidden(const UnitTiming& u, int patterns = 4) {
  return buildPlan(request(PlanKind::Hidden1998, patterns), u).value();
}

TEST(PlanValidator, I1RejectsAnImpossibleGrid) {
  auto u = testUnit();
  auto plan = hidden(u);
  u.frame_rate_hz = 0;
  EXPECT_GE(count(validatePlan(plan, u), "I1"), 1);
}

TEST(PlanValidator, I2EverySlotExactlyOneRole) {
  const auto u = testUnit();
  auto plan = hidden(u);
  plan.frames[3].projectors[0].pop_back();  // slot 23 has no role
  const auto v = validatePlan(plan, u);
  EXPECT_TRUE(mentions(v, "I2", "frame 3 projector 0 23 slots have a role: expected 24"))
      << v[0].describe();
}

TEST(PlanValidator, I2CodeSetMustBeComplete) {
  const auto u = testUnit();
  auto plan = hidden(u, 4);
  // Drop the frame that captures pattern 2.
  plan.frames.erase(plan.frames.begin() + 4);
  EXPECT_TRUE(mentions(validatePlan(plan, u), "I2", "pattern 2 is never captured"));
}

TEST(PlanValidator, I3PatternWithoutComplementInItsFrame) {
  const auto u = testUnit();
  auto plan = hidden(u);
  plan.frames[2].projectors[0][1] = Slot{SlotRole::Display, kLedGreen, 30};
  const auto v = validatePlan(plan, u);
  EXPECT_TRUE(mentions(v, "I3", "frame 2 projector 0 pattern 0 shown 1 more times"));
}

TEST(PlanValidator, I3PairTooFarApart) {
  const auto u = testUnit();
  auto plan = hidden(u);
  std::swap(plan.frames[2].projectors[0][1], plan.frames[2].projectors[0][5]);
  EXPECT_TRUE(
      mentions(validatePlan(plan, u), "I3", "5 slots from its complement: expected at most 1"));
}

TEST(PlanValidator, I3DoesNotApplyToVisibleCalibration) {
  const auto u = testUnit();
  auto plan = buildPlan(request(PlanKind::Calibration, 4), u).value();
  EXPECT_EQ(count(validatePlan(plan, u), "I3"), 0);
}

TEST(PlanValidator, I4ExposureMustFitTheSlot) {
  auto u = testUnit();
  u.cameras[0].exposure = microseconds(690);
  const auto plan = hidden(u);
  const auto v = validatePlan(plan, u);
  EXPECT_EQ(count(v, "I4"), static_cast<int>(plan.frames.size()));  // every trigger, all listed
  EXPECT_TRUE(mentions(v, "I4", "+ exposure 690.000 us = 718.000 us exceeds the slot 694.444 us"))
      << v[0].describe();
}

TEST(PlanValidator, I4ExposureMustStartAfterSettle) {
  const auto u = testUnit();
  auto plan = hidden(u);
  plan.frames[0].triggers[0].offset = Nanos(0);
  EXPECT_TRUE(mentions(validatePlan(plan, u), "I4", "before the mirror settle margin 20.000 us"));
}

TEST(PlanValidator, I4TriggerOnlyInCaptureSlotsWithOthersDark) {
  const auto u = testUnit(2, 1);
  auto plan = hidden(u);
  plan.frames[0].triggers[0].slot = 10;  // a display slot
  plan.frames[1].projectors[1][plan.frames[1].triggers[0].slot] =
      Slot{SlotRole::Display, kLedGreen, 0};
  const auto v = validatePlan(plan, u);
  EXPECT_TRUE(mentions(v, "I4", "trigger in a display slot"));
  EXPECT_TRUE(mentions(v, "I4", "projector 1 shows display while camera 0 captures projector 0"));
}

TEST(PlanValidator, I5ControllerLimits) {
  auto u = testUnit();
  u.projectors[0].max_planes_per_frame = 16;
  u.projectors[0].plane_exposure = microseconds(600);  // neither equal to 694 nor 230 shorter
  const auto v = validatePlan(hidden(u), u);
  EXPECT_TRUE(mentions(v, "I5", "24 planes a frame: dlpc350 takes at most 16"));
  EXPECT_TRUE(mentions(v, "I5", "at least 230.000 us shorter"));
  u = testUnit();
  u.frame_rate_hz = 240;
  u.projectors[0].min_plane_exposure = microseconds(235);
  const auto w = validatePlan(buildPlan(request(PlanKind::DisplayOnly), u).value(), u);
  EXPECT_TRUE(mentions(w, "I5", "frame rate 240"));
  EXPECT_TRUE(mentions(w, "I5", "below the controller's minimum 235.000 us"));
}

TEST(PlanValidator, I6CameraRateAndReadout) {
  auto u = testUnit();
  auto fast_unit = u;
  fast_unit.cameras[0].max_fps = 1440;
  fast_unit.cameras[0].readout = Nanos(0);
  const auto plan = buildPlan(request(PlanKind::FastScan, 4), fast_unit).value();
  const auto v = validatePlan(plan, u);  // the 60 fps camera cannot follow
  EXPECT_GE(count(v, "I6"), 10);
  EXPECT_TRUE(mentions(v, "I6", "frames/s needs"));
  EXPECT_TRUE(mentions(v, "I6", "readout 8000.000 us do not fit"));
  u.cameras[0].max_exposure = microseconds(100);
  EXPECT_TRUE(mentions(validatePlan(hidden(u), u), "I6", "camera accepts"));
}

TEST(PlanValidator, I7BudgetsAndRealtimeRules) {
  auto u = testUnit();
  u.tasks.push_back(TaskSpec{"render", 1, microseconds(100), 0, TaskThread::Worker, true});
  u.tasks.push_back(TaskSpec{"mesh", 1, microseconds(20000), 0, TaskThread::Worker, false});
  u.tasks.push_back(TaskSpec{"heavy_rt", 1, microseconds(400), 0, TaskThread::Realtime, false});
  u.tasks.push_back(TaskSpec{"zero", 0, microseconds(0), 0, TaskThread::Worker, false});
  const auto v = validatePlan(hidden(u), u);
  EXPECT_TRUE(mentions(v, "I7", "task 'render' appears twice"));
  EXPECT_TRUE(mentions(v, "I7", "worker task budgets add up to"));
  EXPECT_TRUE(mentions(v, "I7", "real-time task 'heavy_rt' budget 400.000 us exceeds 50.000 us"));
  EXPECT_TRUE(mentions(v, "I7", "task 'zero'"));
}

TEST(PlanValidator, AllViolationsAtOnce) {
  auto u = testUnit();
  u.cameras[0].exposure = microseconds(690);
  u.projectors[0].max_planes_per_frame = 8;
  u.tasks.push_back(TaskSpec{"heavy_rt", 1, microseconds(400), 0, TaskThread::Realtime, false});
  auto plan = hidden(u);
  plan.frames[2].projectors[0][1] = Slot{SlotRole::Display, kLedGreen, 30};
  const auto v = validatePlan(plan, u);
  EXPECT_GE(count(v, "I3"), 1);
  EXPECT_GE(count(v, "I4"), 6);
  EXPECT_GE(count(v, "I5"), 1);
  EXPECT_GE(count(v, "I7"), 1);
}

TEST(PlanValidator, SlackIsWhatRemainsOfTheSlot) {
  const auto u = testUnit();
  const auto plan = hidden(u);
  const auto& t = plan.frames[0].triggers[0];
  // 694444 - (18 offset + 10 latency + 600 exposure) us
  EXPECT_EQ(triggerSlack(t, Nanos(694'444), u.cameras[0]).count(), 694'444 - 628'000);
}

}  // namespace
}  // namespace procam::sched
