// The shipped unit files load with the values they say, presets and defaults fill what they do
// not say, and each builds a plan that validates clean.
#include <gtest/gtest.h>

#include <algorithm>

#include "hw/unit_defaults.hpp"
#include "hw/unit_description.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::hw {
namespace {

using std::chrono::microseconds;

std::string unitPath(const std::string& name) {
  return (test::sourceDir() / "hw" / "units" / (name + ".yaml")).string();
}

UnitDescription load(const std::string& name) {
  auto u = loadUnitFile(unitPath(name));
  EXPECT_TRUE(u.has_value()) << u.error();
  return u.value_or(UnitDescription{});
}

std::string violations(const UnitDescription& u, sched::PlanRequest request) {
  auto plan = sched::buildPlan(request, u.timing);
  if (!plan) return "build failed: " + plan.error();
  std::string out;
  for (const auto& v : sched::validatePlan(*plan, u.timing)) out += v.describe() + "\n";
  return out;
}

class ShippedUnit : public testing::TestWithParam<const char*> {};

TEST_P(ShippedUnit, LoadsAndEveryScanningPlanItRunsIsValid) {
  const UnitDescription u = load(GetParam());
  ASSERT_FALSE(u.projectors.empty());
  EXPECT_EQ(u.source_file, unitPath(GetParam()));
  EXPECT_EQ(u.timing.projectors.size(), u.projectors.size());
  EXPECT_EQ(u.timing.cameras.size(), u.cameras.size());
  EXPECT_EQ(violations(u, u.plan), "") << "unit's own plan " << sched::planKindName(u.plan.kind);
  auto display = u.plan;
  display.kind = sched::PlanKind::DisplayOnly;
  EXPECT_EQ(violations(u, display), "");
}

INSTANTIATE_TEST_SUITE_P(Units, ShippedUnit, testing::Values("lc4500", "office1998", "default"));

TEST(UnitDescription, Lc4500IsOneDlpc350AndOneTriggeredV4l2Camera) {
  const UnitDescription u = load("lc4500");
  EXPECT_EQ(u.name, "lc4500");
  EXPECT_EQ(u.plan.kind, sched::PlanKind::Hidden1998);
  ASSERT_EQ(u.projectors.size(), 1u);
  const auto& p = u.projectors[0];
  EXPECT_EQ(p.width, 912);
  EXPECT_EQ(p.height, 1140);
  EXPECT_EQ(p.controller, "dlpc350");
  EXPECT_EQ(p.usb, "0451:6401");
  EXPECT_EQ(p.frame_start_line, "gpiochip0:17");
  // The DLPC350 preset, since the file overrides none of it.
  const auto& pt = u.timing.projectors[0];
  EXPECT_EQ(pt.name, "lc4500");
  EXPECT_EQ(pt.max_planes_per_frame, 24);
  EXPECT_EQ(pt.min_dark_gap, microseconds(230));
  EXPECT_EQ(pt.min_plane_exposure, sched::Nanos(236'687));
  EXPECT_EQ(pt.max_frame_rate_hz, 60);
  ASSERT_EQ(u.cameras.size(), 1u);
  const auto& c = u.cameras[0];
  EXPECT_EQ(c.backend, "v4l2");
  EXPECT_EQ(c.device, "/dev/video0");
  EXPECT_EQ(c.trigger_line, "gpiochip0:22");
  EXPECT_EQ(c.pixel_format, "GREY");
  EXPECT_EQ(c.width, 1280);
  EXPECT_DOUBLE_EQ(c.gain, 2.0);
  const auto& ct = u.timing.cameras[0];
  EXPECT_EQ(ct.exposure, microseconds(500));
  EXPECT_EQ(ct.trigger_latency_max, microseconds(40));
  EXPECT_EQ(ct.readout, microseconds(5000));
  EXPECT_EQ(u.timing.settle, microseconds(20));
  EXPECT_EQ(u.lock.nominal_period, sched::Nanos(16'666'667));
  EXPECT_TRUE(u.realtime.fifo);
  EXPECT_EQ(u.realtime.cpu, 1);
  EXPECT_EQ(u.realtime.prefault_stack_bytes, 256u * 1024u);
  ASSERT_EQ(u.timing.tasks.size(), 7u);
  EXPECT_EQ(u.timing.tasks[5].name, "present");
  EXPECT_EQ(u.timing.tasks[5].thread, sched::TaskThread::Realtime);
  EXPECT_TRUE(u.timing.tasks[5].essential);
}

TEST(UnitDescription, Office1998IsFiveProjectorsTwoCamerasAndATrackedViewer) {
  const UnitDescription u = load("office1998");
  ASSERT_EQ(u.projectors.size(), 5u);
  for (const auto& p : u.projectors) {
    EXPECT_EQ(p.width, 800);
    EXPECT_EQ(p.height, 600);
  }
  ASSERT_EQ(u.cameras.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(u.cameras[i].width, 640);
    EXPECT_EQ(u.cameras[i].height, 480);
    EXPECT_EQ(u.timing.cameras[i].max_fps, 60);
    EXPECT_EQ(u.timing.cameras[i].name, u.cameras[i].name);
  }
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(u.timing.projectors[i].name, u.projectors[i].name);
  EXPECT_TRUE(u.viewer.tracked);
  EXPECT_DOUBLE_EQ(u.viewer.position_m[2], 1.2);
  EXPECT_EQ(u.timing.frame_rate_hz, 60);
  EXPECT_EQ(u.plan.kind, sched::PlanKind::Hidden1998);
  // The file lists no tasks: the default table.
  const auto defaults = defaultTasks();
  ASSERT_EQ(u.timing.tasks.size(), defaults.size());
  for (std::size_t i = 0; i < defaults.size(); ++i)
    EXPECT_EQ(u.timing.tasks[i].name, defaults[i].name);
}

TEST(UnitDescription, DefaultIsTheOfficeUnitSimulated) {
  const UnitDescription office = load("office1998");
  const UnitDescription sim = load("default");
  ASSERT_EQ(sim.projectors.size(), office.projectors.size());
  ASSERT_EQ(sim.cameras.size(), office.cameras.size());
  for (const auto& c : sim.cameras) {
    EXPECT_EQ(c.backend, "sim");
    EXPECT_EQ(c.trigger_line, "");
  }
  for (const auto& p : sim.projectors) EXPECT_EQ(p.scanout_connector, "");
  for (std::size_t i = 0; i < sim.cameras.size(); ++i) {
    EXPECT_EQ(sim.timing.cameras[i].exposure, office.timing.cameras[i].exposure);
    EXPECT_EQ(sim.timing.cameras[i].max_fps, office.timing.cameras[i].max_fps);
  }
  EXPECT_EQ(sim.plan.kind, office.plan.kind);
  EXPECT_EQ(sim.plan.code_patterns, office.plan.code_patterns);
  EXPECT_FALSE(sim.realtime.fifo);
}

TEST(DefaultTasks, FitAFrameOnOneWorkerWithTheDefaultHeadroom) {
  const auto tasks = defaultTasks();
  for (const char* name :
       {"capture", "decode", "triangulate", "model", "render", "present", "diagnostics"})
    EXPECT_TRUE(std::any_of(tasks.begin(), tasks.end(), [&](auto& t) { return t.name == name; }))
        << name;
  double worker_ns = 0;
  for (const auto& t : tasks) {
    if (t.name == "render" || t.name == "present") {
      EXPECT_TRUE(t.essential) << t.name;
    }
    if (t.name == "present") {
      EXPECT_EQ(t.thread, sched::TaskThread::Realtime);
    }
    if (t.thread == sched::TaskThread::Worker)
      worker_ns += static_cast<double>(t.budget.count()) / t.period_frames;
  }
  EXPECT_LE(worker_ns, 16'666'667 * 0.8);
}

TEST(ControllerPreset, KnowsTheControllersOfTheSchema) {
  for (auto name : kControllers) EXPECT_TRUE(controllerPreset(name).has_value()) << name;
  EXPECT_FALSE(controllerPreset("dlpc3000").has_value());
  EXPECT_EQ(controllerPreset("dlpc900")->min_plane_exposure, microseconds(105));
}

// A unit that says little: required keys only.
constexpr const char* kMinimal = R"(name: bench
projectors:
  - {name: p0, width: 912, height: 1140, controller: dlpc350}
cameras:
  - {name: c0, width: 1280, height: 1024, backend: sim, max_fps: 120, exposure_us: 500}
)";

TEST(ParseUnitText, DefaultsFillWhatTheFileDoesNotSay) {
  auto u = parseUnitText(kMinimal, "minimal.yaml");
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->source_file, "minimal.yaml");
  EXPECT_EQ(u->timing.slots_per_frame, 24);
  EXPECT_EQ(u->timing.frame_rate_hz, 60);
  EXPECT_EQ(u->plan.kind, sched::PlanKind::DisplayOnly);
  EXPECT_EQ(u->plan.display_leds, "g");
  EXPECT_EQ(u->cameras[0].pixel_format, "GREY");
  EXPECT_EQ(u->cameras[0].device, "");
  EXPECT_FALSE(u->viewer.tracked);
  EXPECT_EQ(u->timing.tasks.size(), defaultTasks().size());
  EXPECT_EQ(u->lock.lock_after, sched::FrameLockConfig{}.lock_after);
}

TEST(ParseUnitText, DecimalMicrosecondsBecomeWholeNanoseconds) {
  std::string text = kMinimal;
  text.replace(text.find("exposure_us: 500"), 16, "exposure_us: 236.5");
  text += "timing: {settle_us: 0.0004, frame_rate_hz: 59.94}\n";
  auto u = parseUnitText(text, "t.yaml");
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->timing.cameras[0].exposure, sched::Nanos(236'500));
  EXPECT_EQ(u->timing.settle, sched::Nanos(0));
  EXPECT_DOUBLE_EQ(u->timing.frame_rate_hz, 59.94);
  EXPECT_EQ(u->lock.nominal_period, sched::Nanos(16'683'350));
}

TEST(ParseUnitText, ControllerPresetYieldsToOverrides) {
  std::string text = kMinimal;
  text.replace(text.find("controller: dlpc350}"), 20,
               "controller: dlpc350, min_plane_exposure_us: 300, max_frame_rate_hz: 59}");
  auto u = parseUnitText(text, "t.yaml");
  ASSERT_TRUE(u) << u.error();
  const auto& p = u->timing.projectors[0];
  EXPECT_EQ(p.min_plane_exposure, microseconds(300));
  EXPECT_EQ(p.max_frame_rate_hz, 59);
  EXPECT_EQ(p.min_dark_gap, microseconds(230));  // not overridden: the preset's
}

TEST(ParseUnitText, TimingVectorsFollowTheFileOrder) {
  std::string text = kMinimal;
  text += "tasks:\n  - {name: b, budget_us: 10}\n  - {name: a, budget_us: 20, thread: realtime}\n";
  text.replace(
      text.find("  - {name: c0"), 0,
      "  - {name: c9, width: 64, height: 64, backend: sim, max_fps: 30, exposure_us: 100}\n");
  auto u = parseUnitText(text, "t.yaml");
  ASSERT_TRUE(u) << u.error();
  ASSERT_EQ(u->cameras.size(), 2u);
  EXPECT_EQ(u->cameras[0].name, "c9");
  EXPECT_EQ(u->timing.cameras[0].name, "c9");
  EXPECT_EQ(u->timing.cameras[0].max_fps, 30);
  EXPECT_EQ(u->timing.cameras[1].name, "c0");
  ASSERT_EQ(u->timing.tasks.size(), 2u);
  EXPECT_EQ(u->timing.tasks[0].name, "b");
  EXPECT_EQ(u->timing.tasks[1].thread, sched::TaskThread::Realtime);
}

// The target a charged run's figures stand for: the machine the simulation runs on unless the
// unit file names another, with the factors and where they came from.
TEST(ParseUnitText, TheTargetMachineIsThisOneUnlessNamed) {
  auto plain = parseUnitText(kMinimal, "t.yaml");
  ASSERT_TRUE(plain) << plain.error();
  EXPECT_EQ(plain->target.cpu_scale, 1.0);
  EXPECT_EQ(plain->target.gpu_scale, 1.0);
  std::string text = kMinimal;
  text +=
      "target:\n  name: a quad-core board\n  cpu_scale: 3.5\n  gpu_scale: 8\n"
      "  source: render_bench and decode benches on both machines\n";
  auto u = parseUnitText(text, "t.yaml");
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->target.name, "a quad-core board");
  EXPECT_EQ(u->target.cpu_scale, 3.5);
  EXPECT_EQ(u->target.gpu_scale, 8.0);
  EXPECT_EQ(u->target.source, "render_bench and decode benches on both machines");
}

}  // namespace
}  // namespace procam::hw
