// The plan rules I4-I7 reached through unit descriptions: a file that loads (every value in its
// range) but describes a unit on which the plan cannot keep its timing is rejected by the plan
// validator under the right rule, with the numbers from the file. I2 and I3 are properties of
// the built plan that no unit file can break (the builder always covers every slot and sets
// pairs adjacent); tests/sched covers them on hand-made plans.
#include <gtest/gtest.h>

#include <algorithm>

#include "hw/unit_description.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"

namespace procam::hw {
namespace {

// One DLPC350 and one camera that keep every rule with the hidden plan; each test changes a part.
struct Parts {
  std::string timing = "settle_us: 20";
  std::string projector = "controller: dlpc350";
  std::string camera = "exposure_us: 500, trigger_latency_min_us: 5, trigger_latency_max_us: 40";
  std::string kind = "hidden";
  std::string tasks = "";  // the default table
};

std::string unitText(const Parts& p = {}) {
  return "name: rules\n"
         "timing: {" +
         p.timing +
         "}\n"
         "plan: {kind: " +
         p.kind +
         ", code_patterns: 4}\n"
         "projectors:\n"
         "  - {name: p0, width: 912, height: 1140, " +
         p.projector +
         "}\n"
         "cameras:\n"
         "  - {name: c0, width: 640, height: 480, backend: sim, max_fps: 60, readout_us: 8000,\n"
         "     " +
         p.camera + "}\n" + p.tasks;
}

std::vector<sched::Violation> violationsOf(const std::string& text) {
  auto u = parseUnitText(text, "rules.yaml");
  EXPECT_TRUE(u) << (u ? "" : u.error());
  if (!u) return {};
  auto plan = sched::buildPlan(u->plan, u->timing);
  EXPECT_TRUE(plan) << (plan ? "" : plan.error());
  if (!plan) return {};
  return sched::validatePlan(*plan, u->timing);
}

int count(const std::vector<sched::Violation>& v, const std::string& rule) {
  return static_cast<int>(
      std::count_if(v.begin(), v.end(), [&](auto& x) { return x.rule == rule; }));
}

bool mentions(const std::vector<sched::Violation>& v, const std::string& rule,
              const std::string& text) {
  return std::any_of(v.begin(), v.end(), [&](auto& x) {
    return x.rule == rule && x.describe().find(text) != std::string::npos;
  });
}

std::string all(const std::vector<sched::Violation>& v) {
  std::string out;
  for (const auto& x : v) out += x.describe() + "\n";
  return out;
}

TEST(UnitPlanRules, TheBaseUnitIsClean) {
  EXPECT_EQ(all(violationsOf(unitText())), "");
}

TEST(UnitPlanRules, I4LatencyAndSettleWithTheExposureMustFitTheSlot) {
  // 15 us offset (settle 20 - least latency 5) + 200 us worst latency + 500 us > 694.444 us, in
  // every one of the 2 + 4 frames of the code set.
  const auto v = violationsOf(unitText(
      {.camera = "exposure_us: 500, trigger_latency_min_us: 5, trigger_latency_max_us: 200"}));
  EXPECT_EQ(count(v, "I4"), 6) << all(v);
  EXPECT_TRUE(mentions(v, "I4",
                       "offset 15.000 us + worst trigger latency 200.000 us + exposure "
                       "500.000 us = 715.000 us exceeds the slot 694.444 us"))
      << all(v);
  EXPECT_EQ(static_cast<int>(v.size()), count(v, "I4"));
}

TEST(UnitPlanRules, I5DlpcFrameRateAndExposureGap) {
  auto v = violationsOf(unitText({.timing = "settle_us: 20, frame_rate_hz: 75"}));
  EXPECT_TRUE(mentions(v, "I5", "frame rate 75.000000 Hz: dlpc350 accepts 50.000000 to 60.000000"))
      << all(v);
  // 600 us in a 694 us slot: neither equal to it nor 230 us shorter.
  v = violationsOf(unitText({.projector = "controller: dlpc350, plane_exposure_us: 600"}));
  EXPECT_TRUE(mentions(v, "I5", "at least 230.000 us shorter")) << all(v);
  EXPECT_EQ(
      count(violationsOf(unitText({.projector = "controller: dlpc350, plane_exposure_us: 400"})),
            "I5"),
      0);
}

TEST(UnitPlanRules, I6FastPlanOutrunsA60FpsCamera) {
  const auto v = violationsOf(unitText({.kind = "fast"}));
  EXPECT_GT(count(v, "I6"), 0) << all(v);
  EXPECT_TRUE(mentions(v, "I6", "camera's 60.000000 frames/s needs")) << all(v);
  EXPECT_TRUE(mentions(v, "I6", "readout 8000.000 us do not fit")) << all(v);
}

TEST(UnitPlanRules, I6ExposureOutsideTheCameraRange) {
  const auto v = violationsOf(unitText({.camera = "exposure_us: 500, min_exposure_us: 600"}));
  EXPECT_TRUE(mentions(v, "I6", "exposure 500.000 us: camera accepts 600.000 us")) << all(v);
}

TEST(UnitPlanRules, I7BudgetsOverTheFrameAndAHeavyRealtimeTask) {
  const auto v =
      violationsOf(unitText({.tasks = "tasks:\n"
                                      "  - {name: render, budget_us: 9000, essential: true}\n"
                                      "  - {name: decode, budget_us: 9000}\n"
                                      "  - {name: present, budget_us: 200, thread: realtime}\n"}));
  EXPECT_EQ(count(v, "I7"), 2) << all(v);
  EXPECT_TRUE(mentions(v, "I7", "worker task budgets add up to 18000.0 us")) << all(v);
  EXPECT_TRUE(mentions(v, "I7", "real-time task 'present' budget 200.000 us exceeds 50.000 us"))
      << all(v);
  // Two workers carry it.
  EXPECT_EQ(count(violationsOf(unitText({.timing = "worker_threads: 2",
                                         .tasks = "tasks:\n"
                                                  "  - {name: render, budget_us: 9000}\n"
                                                  "  - {name: decode, budget_us: 9000}\n"})),
                  "I7"),
            0);
}

}  // namespace
}  // namespace procam::hw
