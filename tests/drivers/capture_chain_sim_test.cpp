// The whole capture chain in simulation, all real driver code: the executive fires triggers into
// the GPIO trigger sink, the simulated chip carries the pulse to a simulated triggered camera, the
// frames come back through the V4L2 camera driver, and the frame matcher gives each its (frame,
// slot, role, pattern) -- or marks it invalid.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "drivers/v4l2_camera.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/sim/sim_triggered_camera.hpp"
#include "hw/sim/sim_v4l2_device.hpp"
#include "sched/executive.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::drivers {
namespace {

using sched::Nanos;

TEST(CaptureChain, TriggersToMatchedFramesWithDrops) {
  sched::SimulatedClock clock;
  hw::sim::SimGpioConfig gcfg;
  gcfg.output_latency = Nanos(2'000);
  gcfg.output_jitter = Nanos(1'000);
  hw::sim::SimGpioChip chip(clock, gcfg);
  chip.connect(5, 20);  // trigger output -> camera's trigger input
  hw::sim::SimV4l2Device node;
  hw::sim::SimTriggeredCameraConfig ccfg;
  ccfg.trigger_line = 20;
  ccfg.latency = Nanos(10'000);
  ccfg.jitter = Nanos(4'000);
  ccfg.drop_every = 7;
  auto simcam = hw::sim::SimTriggeredCamera::create(chip, node, ccfg);
  ASSERT_TRUE(simcam.has_value()) << simcam.error().message;

  V4l2Camera cam(node.open());
  CameraConfig cc;
  cc.buffers = 8;
  ASSERT_TRUE(cam.configure(cc).has_value());
  ASSERT_TRUE(cam.start().has_value());

  sched::UnitTiming unit;
  unit.projectors.push_back(sched::ProjectorTiming{.name = "p0", .controller = "dlpc350"});
  sched::CameraTiming ct;
  ct.name = "c0";
  ct.exposure = Nanos(400'000);
  ct.trigger_latency_min = Nanos(10'000);
  ct.trigger_latency_max = Nanos(20'000);
  unit.cameras.push_back(ct);
  sched::PlanRequest req;
  req.kind = sched::PlanKind::Hidden1998;
  req.code_patterns = 5;
  const sched::SlotPlan plan = sched::buildPlan(req, unit).value();

  auto outs = chip.requestOutputs(OutputRequest{{5}, "triggers", false, 0});
  ASSERT_TRUE(outs.has_value());
  FrameMatcher matcher(
      0, MatchConfig{Nanos(10'000), Nanos(20'000), Nanos(5'000), ct.exposure, Nanos(0)});
  constexpr int kFrames = 70;
  // The capture task: each frame it takes the fired triggers, lets the camera expose, and matches
  // what came back (the daemon's capture task does the same on a unit).
  unit.tasks.push_back(sched::TaskSpec{.name = "capture",
                                       .period_frames = 1,
                                       .budget = Nanos(2'000'000),
                                       .thread = sched::TaskThread::Worker});
  std::vector<MatchResult> results;
  std::vector<std::uint32_t> sequences;
  std::string failure;
  {
    GpioTriggerSink sink(clock, std::move(*outs), {{0, Nanos(20'000)}});
    sched::ExecutiveConfig ec;
    ec.unit = unit;
    ec.plan = plan;
    sched::Executive exec(clock, ec, &sink);
    auto bound = exec.bind("capture", [&](const sched::TaskContext&) {
      sched::TriggerEvent ev;
      while (sink.nextFired(&ev)) matcher.addTrigger(ev);
      simcam.value()->service();
      while (true) {
        auto f = cam.dequeue(Nanos(0));
        if (!f) {
          failure = f.error().message;
          return;
        }
        if (!f->has_value()) return;
        results.push_back(matcher.match(**f));
        sequences.push_back((*f)->sequence);
        if (auto r = cam.release(**f); !r) failure = r.error().message;
      }
    });
    ASSERT_TRUE(bound.has_value()) << bound.error();
    exec.run(kFrames);
  }
  EXPECT_EQ(failure, "");
  int matched = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const MatchResult& r = results[i];
    ASSERT_EQ(r.outcome, MatchOutcome::Matched) << "sequence " << sequences[i];
    // The camera's sequence counts every trigger, lost or not: it is the trigger's frame number.
    EXPECT_EQ(r.trigger.frame, static_cast<std::int64_t>(sequences[i]));
    const sched::Slot& s =
        plan.frame(r.trigger.frame).projectors[0][static_cast<std::size_t>(r.trigger.slot)];
    EXPECT_EQ(r.trigger.role, s.role);
    EXPECT_EQ(r.trigger.pattern, s.index);
    EXPECT_TRUE(sched::isCaptureRole(r.trigger.role));
    ++matched;
  }
  // The last frame's trigger fired after the last capture task ran.
  EXPECT_EQ(simcam.value()->triggers(), static_cast<std::uint64_t>(kFrames - 1));
  matcher.expire(clock.now() + Nanos(1'000'000), Nanos(0));
  EXPECT_EQ(matched, (kFrames - 1) - (kFrames - 1) / 7);
  const auto lost = static_cast<std::uint64_t>((kFrames - 1) / 7);
  EXPECT_EQ(matcher.counters().missed, lost + 1);      // and the last trigger, never serviced
  EXPECT_EQ(matcher.counters().sequence_drops, lost);  // the camera reported each gap
  EXPECT_EQ(cam.drops(), matcher.counters().sequence_drops);
}

}  // namespace
}  // namespace procam::drivers
