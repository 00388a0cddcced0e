// The executive on the simulated clock: triggers on the slot grid, counters that match exactly
// what injected wake latency implies (I8), overrun/slip/deferred accounting (I7, I8), and the
// same event trace on every run (I9).
#include <gtest/gtest.h>

#include <fstream>

#include "sched/cost_profile.hpp"
#include "sched/executive.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using test::request;
using test::testUnit;

ExecutiveConfig config(PlanKind kind = PlanKind::Hidden1998, int cameras = 1) {
  ExecutiveConfig c;
  c.unit = testUnit(1, cameras);
  c.plan = buildPlan(request(kind, 10), c.unit).value();
  return c;
}

TEST(Executive, TriggersLandOnTheSlotGrid) {
  SimulatedClock clock;
  RecordingTriggerSink sink;
  auto cfg = config(PlanKind::Hidden1998, 2);
  const FrameGrid grid(TimePoint{}, framePeriodForRate(60), 24);
  Executive exec(clock, cfg, &sink);
  exec.run(120);
  const auto& ev = sink.events();
  ASSERT_EQ(ev.size(), 240u);
  for (const auto& e : ev) {
    EXPECT_EQ(e.scheduled, grid.slotStart(e.frame, e.slot) + microseconds(18));
    EXPECT_EQ(e.fired, e.scheduled);
    EXPECT_TRUE(e.valid);
  }
  // Frame 0 captures white, 1 black, then patterns 0..9, and the cycle repeats.
  EXPECT_EQ(ev[0].role, SlotRole::White);
  EXPECT_EQ(ev[2].role, SlotRole::Black);
  EXPECT_EQ(ev[4].role, SlotRole::Pattern);
  EXPECT_EQ(ev[4].pattern, 0);
  EXPECT_EQ(ev[24].role, SlotRole::White);
  const auto s = exec.stats();
  EXPECT_EQ(s.frames, 120);
  EXPECT_EQ(s.triggers, 240u);
  EXPECT_EQ(s.invalidated, 0u);
  for (const auto& t : s.tasks) {
    const int period = t.name == "triangulate" || t.name == "model" ? 12
                       : t.name == "diagnostics"                    ? 6
                                                                    : 1;
    EXPECT_EQ(t.runs, static_cast<std::uint64_t>(120 / period)) << t.name;
    EXPECT_EQ(t.overruns + t.slips + t.deferred, 0u) << t.name;
  }
}

// What a latency sequence implies, worked out independently of the executive from the rules in
// docs/ARCHITECTURE.md: each timed wake (one whose deadline is still ahead) is late by one draw;
// a frame whose end has passed is skipped with its triggers; a trigger later than its slack is
// invalid.
struct Expected {
  std::int64_t skipped = 0;
  std::uint64_t invalid_late = 0, invalid_skipped = 0, fired = 0;
};

Expected expectedCounters(const ExecutiveConfig& cfg, WakeLatency& draws, std::int64_t frames) {
  const FrameGrid grid(TimePoint{}, framePeriodForRate(cfg.unit.frame_rate_hz), 24);
  Expected e;
  TimePoint now{};
  for (std::int64_t f = 0; f < frames;) {
    const TimePoint start = grid.frameStart(f);
    if (start > now) now = start + draws.next();
    const std::int64_t current = grid.frameAt(now);
    if (current > f) {
      const std::int64_t end = std::min(current, frames);
      for (std::int64_t g = f; g < end; ++g) {
        ++e.skipped;
        e.invalid_skipped += cfg.plan.frame(g).triggers.size();
      }
      f = end;
      if (f >= frames) break;
    }
    for (const auto& t : cfg.plan.frame(f).triggers) {
      const TimePoint at = grid.slotStart(f, t.slot) + t.offset;
      if (at > now) now = at + draws.next();
      ++e.fired;
      if (now - at > triggerSlack(t, grid.slotDuration(t.slot), cfg.unit.cameras[0]))
        ++e.invalid_late;
    }
    ++f;
  }
  return e;
}

void expectCountersMatch(WakeLatency& injected, WakeLatency& replay, std::int64_t frames) {
  SimulatedClock clock;
  RecordingTriggerSink sink(1 << 20);
  auto cfg = config();
  cfg.injected_latency = &injected;
  const Expected want = expectedCounters(cfg, replay, frames);
  Executive exec(clock, cfg, &sink);
  exec.run(frames);
  const auto s = exec.stats();
  EXPECT_EQ(s.frames_skipped, want.skipped);
  EXPECT_EQ(s.invalid_skipped, want.invalid_skipped);
  EXPECT_EQ(s.invalid_late, want.invalid_late);
  EXPECT_EQ(s.triggers, want.fired);
  EXPECT_EQ(s.frames + s.frames_skipped, frames);
  std::uint64_t invalid_events = 0;
  for (const auto& ev : sink.events()) {
    if (!ev.valid) {
      ++invalid_events;
      EXPECT_EQ(ev.reason, InvalidReason::LateTrigger);
    }
  }
  EXPECT_EQ(invalid_events, want.invalid_late);
}

TEST(Executive, FixedLatencyInsideTheSlackKeepsEveryCapture) {
  // Slack is 694.444 - 628 = 66.444 us.
  FixedWakeLatency a(microseconds(60)), b(microseconds(60));
  expectCountersMatch(a, b, 600);
  SimulatedClock clock;
  auto cfg = config();
  FixedWakeLatency lat(microseconds(60));
  cfg.injected_latency = &lat;
  Executive exec(clock, cfg, nullptr);
  exec.run(600);
  const auto st = exec.stats();
  EXPECT_EQ(st.invalidated, 0u);
  EXPECT_DOUBLE_EQ(st.wake.maxUs(), 60);
  EXPECT_DOUBLE_EQ(st.wake.percentileUs(0.5), 60);
}

TEST(Executive, FixedLatencyBeyondTheSlackInvalidatesEveryCapture) {
  // The slot-0 trigger (18 us into the frame) inherits the frame wake's lateness: 90 - 18 us
  // exceeds the 66.444 us slack.
  FixedWakeLatency a(microseconds(90)), b(microseconds(90));
  expectCountersMatch(a, b, 600);
  SimulatedClock clock;
  auto cfg = config();
  FixedWakeLatency lat(microseconds(90));
  cfg.injected_latency = &lat;
  Executive exec(clock, cfg, nullptr);
  exec.run(600);
  EXPECT_EQ(exec.stats().invalid_late, 600u);
}

TEST(Executive, SeededRandomLatency) {
  RandomWakeLatency a(42, microseconds(5), microseconds(30), milliseconds(40));
  RandomWakeLatency b(42, microseconds(5), microseconds(30), milliseconds(40));
  expectCountersMatch(a, b, 3000);
}

TEST(Executive, LatencyFromACyclictestHistogramFile) {
  // The shape FACTS.md reports for a 2-vCPU VM: mostly tens of us, a few ms-long stalls, and
  // a rare one longer than a frame (which skips frames).
  const std::string path = ::testing::TempDir() + "/cyclictest_hist.txt";
  {
    std::ofstream out(path);
    out << "# Histogram\n000010 009000\n000040 000800\n000080 000150\n001400 000040\n"
           "004400 000009\n020000 000001\n# Total: 000010000\n";
  }
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto a = HistogramWakeLatency::fromText(text, path, 9);
  auto b = HistogramWakeLatency::fromText(text, path, 9);
  ASSERT_TRUE(a && b);
  expectCountersMatch(*a, *b, 20000);
}

TEST(Executive, LateWorkIsCountedAsOverrunSlipAndDeferred) {
  SimulatedClock clock;
  auto cfg = config(PlanKind::DisplayOnly);
  Executive exec(clock, cfg, nullptr);
  const Nanos frame = framePeriodForRate(60);
  // decode overruns its 2 ms budget every 10th frame by running three frames long.
  ASSERT_TRUE(exec.bind("decode", [&](const TaskContext& ctx) {
    if (ctx.frame % 10 == 0) ctx.clock.sleepUntil(ctx.clock.now() + 3 * frame);
  }));
  exec.run(100);
  const auto s = exec.stats();
  auto task = [&](const std::string& n) {
    for (const auto& t : s.tasks)
      if (t.name == n) return t;
    return TaskStats{};
  };
  EXPECT_EQ(task("decode").overruns, 10u);
  // While decode runs long, the worker is busy: the render task (essential, same priority as
  // capture) queues and runs late; optional capture releases are superseded.
  EXPECT_EQ(task("render").runs, 100u);  // essential: never dropped
  EXPECT_GT(task("render").slips, 0u);
  EXPECT_GT(task("capture").deferred, 0u);
  EXPECT_EQ(task("capture").runs + task("capture").deferred, 100u);
  EXPECT_EQ(task("present").runs, 100u);  // the real-time hand-off runs every frame
}

TEST(Executive, RealtimeTaskOverrunIsCounted) {
  SimulatedClock clock;
  auto cfg = config(PlanKind::DisplayOnly);
  Executive exec(clock, cfg, nullptr);
  ASSERT_TRUE(exec.bind("present", [](const TaskContext& ctx) {
    if (ctx.frame == 5) ctx.clock.sleepUntil(ctx.clock.now() + microseconds(45));
  }));
  exec.run(20);
  for (const auto& t : exec.stats().tasks)
    if (t.name == "present") {
      EXPECT_EQ(t.overruns, 1u);
      EXPECT_EQ(t.max, microseconds(45));
    }
  EXPECT_FALSE(exec.bind("nope", {}).has_value());
}

// On the charged clock (I11) work that really takes 5 ms of CPU in decode's 2 ms budget is an
// overrun because it took that long, not because a test slept; the same work on the free clock
// costs nothing. The real-time thread, on its own core, keeps every frame. (Bounds leave room for
// the host: a VM can add a stolen millisecond to a thread's CPU time, so "at least" where the
// count could grow by such a hiccup.)
TEST(Executive, ChargedWorkBeyondItsBudgetOverruns) {
  auto decodeStats = [](SimulatedClockOptions options) {
    SimulatedClock clock(TimePoint{}, options);
    auto cfg = config(PlanKind::DisplayOnly);
    Executive exec(clock, cfg, nullptr);
    EXPECT_TRUE(exec.bind("decode", [](const TaskContext& ctx) {
      if (ctx.frame % 10 == 0) test::burnCpu(milliseconds(5));
    }));
    exec.run(100);
    const auto s = exec.stats();
    EXPECT_EQ(s.frames, 100);
    EXPECT_EQ(s.frames_skipped, 0);
    for (const auto& t : s.tasks)
      if (t.name == "decode") return t;
    return TaskStats{};
  };
  const TaskStats charged = decodeStats({ClockCost::Charged, 1.0});
  EXPECT_GE(charged.overruns, 10u);
  EXPECT_LE(charged.overruns, 20u);
  EXPECT_GE(charged.max, milliseconds(5));
  // One run in ten computes 5 ms: the median is a no-op's, the 99th percentile the 5 ms.
  EXPECT_EQ(charged.run_times.count(), charged.runs);
  EXPECT_LT(charged.run_times.percentileUs(0.5), 1000.0);
  EXPECT_GE(charged.run_times.percentileUs(0.99), 5000.0);
  const TaskStats free = decodeStats({});
  EXPECT_EQ(free.overruns, 0u);
  EXPECT_EQ(free.max, Nanos(0));
}

// A profile whose decode task costs `lo` to `hi` us, evenly over its percentiles.
CostProfile decodeCosts(double lo, double hi) {
  std::string text = "task decode";
  for (int i = 0; i < CostProfile::kPoints; ++i)
    text += " " + std::to_string(lo + (hi - lo) * i / (CostProfile::kPoints - 1));
  auto p = CostProfile::parse(text + "\n", "test");
  EXPECT_TRUE(p) << p.error();
  return p ? *p : CostProfile{};
}

std::pair<TaskStats, std::uint64_t> modelledRun(const CostProfile& costs, std::uint64_t seed) {
  SimulatedClock clock(TimePoint{}, {ClockCost::Modelled, 1.0, 1.0});
  auto cfg = config(PlanKind::DisplayOnly);
  cfg.costs = &costs;
  cfg.cost_seed = seed;
  Executive exec(clock, cfg, nullptr);
  exec.run(200);
  const auto s = exec.stats();
  for (const auto& t : s.tasks)
    if (t.name == "decode") return {t, s.trace_hash};
  return {TaskStats{}, s.trace_hash};
}

// The modelled clock charges each run what the profile draws for its task, nothing of the host's
// time: a decode costing 1 to 3 ms against its 2 ms budget overruns about one run in two,
// the same ones from the same seed (the same trace), other ones from another seed.
TEST(Executive, ModelledCostsBindLikeChargedOnesAndRepeatFromTheirSeed) {
  const CostProfile costs = decodeCosts(1000, 3000);
  const auto [a, hash_a] = modelledRun(costs, 7);
  const auto [b, hash_b] = modelledRun(costs, 7);
  const auto [c, hash_c] = modelledRun(costs, 8);
  ASSERT_EQ(a.runs, 200u);
  EXPECT_GT(a.overruns, 70u);
  EXPECT_LT(a.overruns, 130u);
  EXPECT_GE(a.run_times.percentileUs(0.0), 1000 * 0.97);
  EXPECT_LE(a.run_times.maxUs(), 3000.0);
  EXPECT_EQ(hash_a, hash_b);
  EXPECT_EQ(a.overruns, b.overruns);
  EXPECT_NE(hash_a, hash_c);
  // A task the profile lacks, and any task on the charged or free clock, is not drawn for.
  const auto [none, hash_none] = modelledRun(decodeCosts(0, 0), 7);
  EXPECT_EQ(none.overruns, 0u);
}

TEST(CostProfile, RecordedPercentilesReadBackAndBadLinesAreNamed) {
  TaskStats t;
  t.name = "render";
  for (int ms = 1; ms <= 10; ++ms) t.run_times.add(std::chrono::milliseconds(ms));
  const CostProfile p = CostProfile::fromStats({t, TaskStats{}});  // an unrun task is left out
  auto back = CostProfile::parse(p.text(), "costs.txt");
  ASSERT_TRUE(back) << back.error();
  ASSERT_NE(back->task("render"), nullptr);
  EXPECT_EQ(back->task("decode"), nullptr);
  EXPECT_NEAR(back->task("render")->back(), 10'000, 1e-3);
  EXPECT_NEAR(toMicros(CostProfile::draw(*back->task("render"), 1.0)), 10'000, 1e-3);
  auto bad = CostProfile::parse("task render 1 2 3\n", "costs.txt");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(),
            "costs.txt:1: task 'render': 3 run times, expected 101 (the percentiles 0 to 100)");
  bad = CostProfile::parse("# a profile\ntasks render\n", "costs.txt");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("costs.txt:2: 'tasks': expected 'task NAME'"), std::string::npos)
      << bad.error();
  std::string falling = "task x";
  for (int i = 0; i < CostProfile::kPoints; ++i) falling += i == 50 ? " 1" : " 5";
  bad = CostProfile::parse(falling, "costs.txt");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("value '1': expected run times in us, non-negative and "
                             "non-decreasing"),
            std::string::npos)
      << bad.error();
}

std::uint64_t hashOfRun(std::int64_t frames, std::uint64_t seed) {
  SimulatedClock clock;
  RecordingTriggerSink sink(16);
  auto cfg = config(PlanKind::Hidden1998, 2);
  RandomWakeLatency lat(seed, microseconds(2), microseconds(20), milliseconds(5));
  cfg.injected_latency = &lat;
  Executive exec(clock, cfg, nullptr);
  exec.bind("decode", [](const TaskContext& ctx) {
    ctx.clock.sleepUntil(ctx.clock.now() + microseconds(300 + ctx.frame % 7 * 100));
  });
  exec.run(frames);
  const auto s = exec.stats();
  EXPECT_EQ(s.frames + s.frames_skipped, frames);
  // No drift: after an hour the grid is exactly frames * P from the epoch.
  EXPECT_EQ(toNanos(exec.grid().frameStart(frames)), frames * 16'666'667);
  return s.trace_hash;
}

TEST(Executive, OneSimulatedHourIsDeterministic) {
  constexpr std::int64_t kHour = 216'000;
  const std::uint64_t a = hashOfRun(kHour, 1);
  const std::uint64_t b = hashOfRun(kHour, 1);
  EXPECT_EQ(a, b);
  EXPECT_NE(hashOfRun(600, 1), hashOfRun(600, 2));  // the hash does see the latencies
}

}  // namespace
}  // namespace procam::sched
