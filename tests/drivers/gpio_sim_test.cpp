// GPIO trigger sink and frame-edge source on the simulated chip, driven by sched's executive on the
// simulated clock: pulses at the trigger times, edges handed over at the right time.
#include <gtest/gtest.h>

#include <memory>

#include "drivers/gpio_edge_source.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "sched/executive.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::drivers {
namespace {

using hw::sim::SimGpioChip;
using hw::sim::SimGpioConfig;
using sched::Nanos;
using sched::TimePoint;

sched::UnitTiming twoCameras() {
  sched::UnitTiming u;
  u.projectors.push_back(sched::ProjectorTiming{.name = "p0", .controller = "dlpc350"});
  for (int c = 0; c < 2; ++c) {
    sched::CameraTiming cam;
    cam.name = "c" + std::to_string(c);
    cam.exposure = Nanos(300'000 + 100'000 * c);
    cam.trigger_latency_max = Nanos(20'000);
    u.cameras.push_back(cam);
  }
  u.settle = Nanos(50'000);
  return u;
}

sched::SlotPlan hidden(const sched::UnitTiming& u) {
  sched::PlanRequest r;
  r.kind = sched::PlanKind::Hidden1998;
  r.code_patterns = 3;
  r.pair_slot = 4;
  return sched::buildPlan(r, u).value();
}

TEST(GpioTriggerSink, PulsesEachCameraLineAtItsTriggerTime) {
  sched::SimulatedClock clock;
  SimGpioConfig cfg;
  cfg.output_latency = Nanos(3'000);  // the ioctl and the line driver
  SimGpioChip chip(clock, cfg);
  auto outs = chip.requestOutputs(OutputRequest{{5, 9}, "triggers", false, 0});
  ASSERT_TRUE(outs.has_value()) << outs.error().message;
  const sched::UnitTiming unit = twoCameras();
  const sched::SlotPlan plan = hidden(unit);
  constexpr int kFrames = 10;
  std::vector<TimePoint> scheduled[2];
  {
    // Camera 0: 10 us pulses; camera 1: the default width.
    GpioTriggerSink sink(clock, std::move(*outs), {{0, Nanos(10'000)}, {1, Nanos(0)}},
                         GpioTriggerOptions{Nanos(25'000), true});
    sched::ExecutiveConfig ec;
    ec.unit = unit;
    ec.plan = plan;
    sched::Executive exec(clock, ec, &sink);
    exec.run(kFrames);
    sched::TriggerEvent ev;
    while (sink.nextFired(&ev)) {
      EXPECT_EQ(ev.fired, ev.scheduled);  // the simulated clock wakes exactly
      scheduled[ev.camera].push_back(ev.scheduled);
    }
    const auto c = sink.counters();
    EXPECT_EQ(c.pulses, 2u * kFrames);
    EXPECT_EQ(c.write_errors, 0u);
    // Each trigger is the slot start plus the plan's offset, on the executive's grid.
    const sched::FrameGrid& g = exec.grid();
    for (int f = 0; f < kFrames; ++f) {
      const auto& t = plan.frame(f).triggers.at(0);
      EXPECT_EQ(scheduled[0].at(static_cast<std::size_t>(f)), g.slotStart(f, t.slot) + t.offset);
    }
  }
  const Nanos widths[2] = {Nanos(10'000), Nanos(25'000)};
  const unsigned lines[2] = {5, 9};
  for (int cam = 0; cam < 2; ++cam) {
    const auto tr = chip.transitions(lines[cam]);
    ASSERT_EQ(tr.size(), 2u * kFrames) << "camera " << cam;
    for (int f = 0; f < kFrames; ++f) {
      const auto& rise = tr[static_cast<std::size_t>(2 * f)];
      const auto& fall = tr[static_cast<std::size_t>(2 * f + 1)];
      EXPECT_TRUE(rise.level);
      EXPECT_FALSE(fall.level);
      EXPECT_EQ(rise.at, scheduled[cam].at(static_cast<std::size_t>(f)) + cfg.output_latency);
      EXPECT_EQ(fall.at - rise.at, widths[cam]) << "camera " << cam << " frame " << f;
    }
  }
  EXPECT_FALSE(chip.level(5));
  EXPECT_FALSE(chip.level(9));
}

TEST(GpioTriggerSink, InvalidTriggersAreSkippedWhenAskedAndUnknownCamerasCounted) {
  sched::SimulatedClock clock;
  SimGpioChip chip(clock);
  auto outs = chip.requestOutputs(OutputRequest{{1}, "t", false, 0});
  ASSERT_TRUE(outs.has_value());
  GpioTriggerSink sink(clock, std::move(*outs), {{0, Nanos(0)}},
                       GpioTriggerOptions{Nanos(10'000), false});
  sched::TriggerEvent ev;
  ev.camera = 0;
  ev.valid = false;
  ev.reason = sched::InvalidReason::LateTrigger;
  sink.fire(ev);
  ev.camera = 3;
  ev.valid = true;
  sink.fire(ev);
  const auto c = sink.counters();
  EXPECT_EQ(c.skipped_invalid, 1u);
  EXPECT_EQ(c.unknown_camera, 1u);
  EXPECT_EQ(c.pulses, 0u);
  EXPECT_TRUE(chip.transitions(1).empty());
}

TEST(GpioTriggerSink, OverlappingPulsesOnOneLineMerge) {
  sched::SimulatedClock clock;
  SimGpioChip chip(clock);
  auto outs = chip.requestOutputs(OutputRequest{{2}, "t", false, 0});
  ASSERT_TRUE(outs.has_value());
  {
    GpioTriggerSink sink(clock, std::move(*outs), {{0, Nanos(100'000)}});
    // Seated, so that simulated time waits for this thread too.
    auto seat = clock.reserveSeat();
    seat->enter();
    sched::TriggerEvent ev;
    sink.fire(ev);                             // t = 0: high until 100 us
    clock.sleepUntil(sched::atNanos(50'000));  // the lowering thread must not act yet
    sink.fire(ev);                             // t = 50 us: high until 150 us
    clock.sleepUntil(sched::atNanos(400'000));
  }
  const auto tr = chip.transitions(2);
  ASSERT_EQ(tr.size(), 2u);
  EXPECT_EQ(tr[0].at, sched::atNanos(0));
  EXPECT_EQ(tr[1].at, sched::atNanos(150'000));
}

// Counts overlapping set() calls: the sink promises there are none.
class ExclusiveOutputs final : public GpioOutputs {
 public:
  explicit ExclusiveOutputs(std::atomic<int>* overlaps, std::atomic<std::uint64_t>* last)
      : overlaps_(overlaps), last_(last) {}
  LineStatus set(std::uint64_t v) noexcept override {
    if (inside_.fetch_add(1) != 0) overlaps_->fetch_add(1);
    last_->store(v);
    inside_.fetch_sub(1);
    return {};
  }
  std::size_t size() const override { return 2; }
  std::string describe() const override { return "exclusive"; }

 private:
  std::atomic<int> inside_{0};
  std::atomic<int>* overlaps_;
  std::atomic<std::uint64_t>* last_;
};

TEST(GpioTriggerSink, WritersNeverOverlapAndLinesEndLow) {
  sched::MonotonicClock clock;  // real threads racing for real
  std::atomic<int> overlaps{0};
  std::atomic<std::uint64_t> last{99};
  {
    GpioTriggerSink sink(clock, std::make_unique<ExclusiveOutputs>(&overlaps, &last),
                         {{0, Nanos(1'000)}, {1, Nanos(3'000)}});
    sched::TriggerEvent ev;
    for (int i = 0; i < 20'000; ++i) {
      ev.camera = i & 1;
      sink.fire(ev);
    }
  }
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(last.load(), 0u);  // every pulse ended, none outlived the sink
}

TEST(SimGpio, LinesAreRequestedOnce) {
  sched::SimulatedClock clock;
  SimGpioChip chip(clock);
  auto a = chip.requestOutputs(OutputRequest{{3, 4}, "a", false, 0});
  ASSERT_TRUE(a.has_value());
  auto b = chip.requestEdges(EdgeRequest{4, "b", EdgeKind::Rising, false});
  ASSERT_FALSE(b.has_value());
  EXPECT_EQ(b.error().code, ErrorCode::Busy);
  EXPECT_NE(b.error().message.find("line 4"), std::string::npos) << b.error().message;
  a->reset();  // released with the request object
  EXPECT_TRUE(chip.requestEdges(EdgeRequest{4, "b", EdgeKind::Rising, false}).has_value());
  auto range = chip.requestOutputs(OutputRequest{{40}, "c", false, 0});
  ASSERT_FALSE(range.has_value());
  EXPECT_EQ(range.error().code, ErrorCode::InvalidArgument);
}

TEST(GpioEdgeSource, HandsOverRisingEdgesOnceTheyHappened) {
  sched::SimulatedClock clock;
  SimGpioConfig cfg;
  cfg.input_latency = Nanos(5'000);
  cfg.input_jitter = Nanos(2'000);
  SimGpioChip chip(clock, cfg);
  auto in = chip.requestEdges(EdgeRequest{7, "frame-start", EdgeKind::Both, false});
  ASSERT_TRUE(in.has_value());
  GpioEdgeSource src(std::move(*in));
  const Nanos period(16'666'667);
  chip.drivePulses(7, sched::atNanos(1'000'000), period, 5, Nanos(100'000));
  TimePoint edge;
  EXPECT_FALSE(src.nextEdge(clock.now(), &edge));  // nothing has happened yet
  std::vector<TimePoint> got;
  for (int f = 0; f < 6; ++f) {
    clock.sleepUntil(sched::atNanos(1'000'000) + period * f + Nanos(500'000));
    while (src.nextEdge(clock.now(), &edge)) got.push_back(edge);
    EXPECT_EQ(got.size(), static_cast<std::size_t>(std::min(f + 1, 5)));
  }
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const Nanos err = got[static_cast<std::size_t>(i)] - (sched::atNanos(1'000'000) + period * i);
    EXPECT_GE(err, Nanos(5'000));  // stamped by the "kernel" after the line changed
    EXPECT_LE(err, Nanos(7'000));
  }
  EXPECT_EQ(src.errors(), 0u);
}

TEST(GpioEdgeSource, ExecutiveLocksToSimulatedProjectorFrames) {
  sched::SimulatedClock clock;
  SimGpioConfig cfg;
  cfg.input_latency = Nanos(4'000);
  cfg.input_jitter = Nanos(3'000);
  SimGpioChip chip(clock, cfg);
  auto in = chip.requestEdges(EdgeRequest{0, "frame-start", EdgeKind::Rising, false});
  ASSERT_TRUE(in.has_value());
  GpioEdgeSource src(std::move(*in));
  // The projector runs 100 ppm slow and 2.5 ms out of phase with the executive's own clock.
  const Nanos period(16'668'334);
  chip.drivePulses(0, sched::atNanos(2'500'000), period, 80, Nanos(50'000));
  sched::ExecutiveConfig ec;
  ec.unit = twoCameras();
  ec.plan = hidden(ec.unit);
  sched::RecordingTriggerSink sink;
  sched::Executive exec(clock, ec, &sink, &src);
  exec.run(60);
  const auto st = exec.stats();
  EXPECT_EQ(st.lock_state, sched::LockState::Locked);
  EXPECT_NEAR(st.lock_period_ns, static_cast<double>(period.count()), 50.0);
  EXPECT_GE(src.edges(), 55u);
  // Frames late in the run start on the projector's edges (within latency and jitter).
  const sched::FrameGrid& g = exec.grid();
  const TimePoint edge59 = sched::atNanos(2'500'000) + period * 59;
  const std::int64_t f = g.frameAt(edge59 + Nanos(100'000));
  EXPECT_LE(std::abs((g.frameStart(f) - edge59).count()), 10'000);
}

TEST(SimGpio, WiredOutputShowsUpAsInputEdges) {
  sched::SimulatedClock clock;
  SimGpioChip chip(clock);
  chip.connect(1, 2);
  auto out = chip.requestOutputs(OutputRequest{{1}, "o", false, 0});
  auto in = chip.requestEdges(EdgeRequest{2, "i", EdgeKind::Both, false});
  ASSERT_TRUE(out.has_value() && in.has_value());
  ASSERT_TRUE((*out)->set(1).has_value());
  clock.sleepUntil(sched::atNanos(10));
  ASSERT_TRUE((*out)->set(0).has_value());
  GpioEdge e;
  ASSERT_TRUE((*in)->poll(&e).value());
  EXPECT_TRUE(e.rising);
  EXPECT_EQ(e.timestamp, sched::atNanos(0));
  ASSERT_TRUE((*in)->poll(&e).value());
  EXPECT_FALSE(e.rising);
  EXPECT_EQ(e.timestamp, sched::atNanos(10));
  EXPECT_FALSE((*in)->poll(&e).value());
}

}  // namespace
}  // namespace procam::drivers
