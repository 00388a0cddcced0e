// The executive on the simulated clock: triggers on the slot grid, counters that match exactly
// what injected wake latency implies (I8), overrun/slip/deferred accounting (I7, I8), and the
// same event trace on every run (I9).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <vector>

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

// Counters derived by hand from the rules in docs/ARCHITECTURE.md and the test unit, not from a
// model of the loop. The numbers every case below uses:
// - frame f starts at f * P, P = 16,666,667 ns (60 Hz); slot 0 lasts floor(P / 24) = 694,444 ns;
// - the Hidden1998 plan puts each camera's one trigger of a frame in slot 0 at offset
//   settle - trigger_latency_min = 20 - 2 = 18 us, exposing 600 us;
// - its slack is 694,444 - (18,000 + 10,000 (trigger_latency_max) + 600,000) = 66,444 ns: a
//   trigger fired up to 66,444 ns after its time is valid, one more ns makes it invalid;
// - every timed wait of the real-time thread whose deadline is still ahead returns one draw of
//   the injected latency after it; a deadline already passed returns at once, with no draw;
// - frame 0's start is the clock's start, so its first wait is the trigger's (draw 0); with no
//   delay, every later frame f waits for its start (draw 2f-1) and then its trigger (draw 2f);
// - a frame whose end has passed when the thread wakes for it is skipped, its triggers counted
//   invalid and never fired; a frame that is late but not over is processed.
constexpr std::int64_t kP = 16'666'667;
constexpr std::int64_t kSlack = 66'444;
constexpr std::int64_t kTriggerOffset = 18'000;

// Zero, except the one draw named.
class ScriptedLatency final : public WakeLatency {
 public:
  ScriptedLatency(std::uint64_t draw, std::int64_t ns) : draw_(draw), ns_(ns) {}
  Nanos next() override { return Nanos(draws_++ == draw_ ? ns_ : 0); }
  std::uint64_t draws() const { return draws_; }

 private:
  std::uint64_t draw_;
  std::int64_t ns_;
  std::uint64_t draws_ = 0;
};

struct Outcome {
  ExecutiveStats stats;
  std::vector<TriggerEvent> events;
};

Outcome runWith(WakeLatency& latency, std::int64_t frames, int cameras = 1) {
  SimulatedClock clock;
  RecordingTriggerSink sink(1 << 20);
  auto cfg = config(PlanKind::Hidden1998, cameras);
  cfg.injected_latency = &latency;
  Executive exec(clock, cfg, &sink);
  exec.run(frames);
  EXPECT_EQ(sink.overflow(), 0u);
  return {exec.stats(), sink.events()};
}

std::int64_t lateness(const TriggerEvent& e) {
  return (e.fired - e.scheduled).count();
}

// The frames of the fired triggers, and the lateness of those that were invalid.
std::vector<std::int64_t> firedFrames(const Outcome& r) {
  std::vector<std::int64_t> f;
  for (const auto& e : r.events) f.push_back(e.frame);
  return f;
}
std::map<std::int64_t, std::int64_t> invalidLateness(const Outcome& r) {
  std::map<std::int64_t, std::int64_t> m;
  for (const auto& e : r.events)
    if (!e.valid) {
      EXPECT_EQ(e.reason, InvalidReason::LateTrigger) << "frame " << e.frame;
      m[e.frame] = lateness(e);
    }
  return m;
}

TEST(Executive, FixedLatencyInsideTheSlackKeepsEveryCapture) {
  // Frame 0's trigger wait returns 60 us late; every later frame's start wait returns 60 us
  // late, past its trigger's time (18 us), so the trigger fires at once, 42 us late. Both are
  // inside the slack.
  FixedWakeLatency lat(microseconds(60));
  const Outcome r = runWith(lat, 600);
  EXPECT_EQ(r.stats.frames, 600);
  EXPECT_EQ(r.stats.frames_skipped, 0);
  EXPECT_EQ(r.stats.triggers, 600u);
  EXPECT_EQ(r.stats.invalidated, 0u);
  ASSERT_EQ(r.events.size(), 600u);
  EXPECT_EQ(lateness(r.events[0]), 60'000);
  for (std::size_t i = 1; i < r.events.size(); ++i) EXPECT_EQ(lateness(r.events[i]), 42'000);
  // The histogram holds every timed wake; each was 60 us late.
  EXPECT_DOUBLE_EQ(r.stats.wake.maxUs(), 60);
  EXPECT_DOUBLE_EQ(r.stats.wake.percentileUs(0.5), 60);
}

TEST(Executive, FixedLatencyBeyondTheSlackInvalidatesEveryCapture) {
  // 90 us: frame 0's trigger 90 us late, every later one 90 - 18 = 72 us; both past 66.444 us.
  FixedWakeLatency lat(microseconds(90));
  const Outcome r = runWith(lat, 600);
  EXPECT_EQ(r.stats.invalid_late, 600u);
  EXPECT_EQ(r.stats.invalid_skipped, 0u);
  EXPECT_EQ(r.stats.frames_skipped, 0);
}

TEST(Executive, TheSlackItselfIsValidAndOneNanosecondMoreIsNot) {
  // A trigger that inherits its frame's lateness: 18 us + the slack makes frames 1..9 exactly
  // at the slack (valid), while frame 0's own trigger wait is late by all of it (invalid).
  {
    FixedWakeLatency lat{Nanos(kTriggerOffset + kSlack)};
    const Outcome r = runWith(lat, 10);
    EXPECT_EQ(r.stats.invalid_late, 1u);
    EXPECT_EQ((invalidLateness(r)), (std::map<std::int64_t, std::int64_t>{{0, 84'444}}));
  }
  {
    FixedWakeLatency lat{Nanos(kTriggerOffset + kSlack + 1)};
    EXPECT_EQ(runWith(lat, 10).stats.invalid_late, 10u);
  }
  // A trigger's own timed wait: frame 0's at the slack is valid (later frames: 48.4 us), one ns
  // more is not (later frames still 48.4 us).
  {
    FixedWakeLatency lat{Nanos(kSlack)};
    EXPECT_EQ(runWith(lat, 10).stats.invalid_late, 0u);
  }
  {
    FixedWakeLatency lat{Nanos(kSlack + 1)};
    const Outcome r = runWith(lat, 10);
    EXPECT_EQ(r.stats.invalid_late, 1u);
    EXPECT_EQ((invalidLateness(r)), (std::map<std::int64_t, std::int64_t>{{0, kSlack + 1}}));
  }
}

TEST(Executive, AStallPastTheFrameEndSkipsThatFrame) {
  // Draw 3 is frame 2's start wait: 17 ms puts the wake at 2P + 17 ms = 3P + 333,333 ns, inside
  // frame 3. Frame 2 is skipped (its trigger invalid, not fired); frame 3 is processed, its
  // trigger (due at 3P + 18 us) fires at once, 315,333 ns late. Frames 4 and 5 wait normally.
  ScriptedLatency lat(3, 17'000'000);
  const Outcome r = runWith(lat, 6);
  EXPECT_EQ(r.stats.frames, 5);
  EXPECT_EQ(r.stats.frames_skipped, 1);
  EXPECT_EQ(r.stats.triggers, 5u);
  EXPECT_EQ(r.stats.invalid_skipped, 1u);
  EXPECT_EQ(r.stats.invalid_late, 1u);
  EXPECT_EQ(r.stats.invalidated, 2u);
  EXPECT_EQ(firedFrames(r), (std::vector<std::int64_t>{0, 1, 3, 4, 5}));
  EXPECT_EQ(invalidLateness(r), (std::map<std::int64_t, std::int64_t>{{3, 315'333}}));
  // Frame 3 had no waits (its start and its trigger had passed): draws 0 (frame 0), 1-2 (frame
  // 1), 3 (frame 2's stall), 4-5 (frame 4), 6-7 (frame 5).
  EXPECT_EQ(lat.draws(), 8u);
}

TEST(Executive, ALongerStallSkipsEveryFrameItCoversWithEachCamerasTriggers) {
  // Two cameras: two triggers a frame, both due at the same time; the second never waits, so
  // the draws are numbered as with one. Draw 3 (frame 2's start): 2P + 1 ms wakes at
  // 4P + 1,000,000 ns: frames 2 and 3 skipped (4 triggers), frame 4's triggers 982 us late.
  ScriptedLatency lat(3, 2 * kP + 1'000'000);
  const Outcome r = runWith(lat, 6, 2);
  EXPECT_EQ(r.stats.frames, 4);
  EXPECT_EQ(r.stats.frames_skipped, 2);
  EXPECT_EQ(r.stats.triggers, 8u);
  EXPECT_EQ(r.stats.invalid_skipped, 4u);
  EXPECT_EQ(r.stats.invalid_late, 2u);
  EXPECT_EQ(firedFrames(r), (std::vector<std::int64_t>{0, 0, 1, 1, 4, 4, 5, 5}));
  for (const auto& e : r.events) EXPECT_EQ(lateness(e), e.frame == 4 ? 982'000 : 0) << e.frame;
}

TEST(Executive, AStallAtTheEndSkipsOnlyTheFramesOfTheRun) {
  // Four frames; draw 5 is frame 3's start: 40 ms reaches frame 5, but frames 4 and up are not
  // the run's: one frame skipped, three processed.
  ScriptedLatency lat(5, 40'000'000);
  const Outcome r = runWith(lat, 4);
  EXPECT_EQ(r.stats.frames, 3);
  EXPECT_EQ(r.stats.frames_skipped, 1);
  EXPECT_EQ(r.stats.invalid_skipped, 1u);
  EXPECT_EQ(r.stats.invalid_late, 0u);
}

TEST(Executive, AStalledTriggerMakesTheNextFrameLateButKeepsIt) {
  // Draw 2 is frame 1's trigger wait: 17 ms fires it at P + 18 us + 17 ms = 2P + 351,333 ns, 17 ms
  // late. Frame 2 has started but not ended: no wait, not skipped; its trigger (2P + 18 us) fires
  // at once, 333,333 ns late. Frame 3 waits again (draws 3 and 4, zero).
  ScriptedLatency lat(2, 17'000'000);
  const Outcome r = runWith(lat, 5);
  EXPECT_EQ(r.stats.frames, 5);
  EXPECT_EQ(r.stats.frames_skipped, 0);
  EXPECT_EQ(r.stats.invalid_late, 2u);
  EXPECT_EQ(invalidLateness(r),
            (std::map<std::int64_t, std::int64_t>{{1, 17'000'000}, {2, 333'333}}));
  EXPECT_EQ(lat.draws(), 7u);
}

// Long random runs: no hand-derived totals, but what must hold of any run. Every frame is
// processed or skipped; every trigger of the plan is fired or counted invalid with its skipped
// frame; each fired trigger is valid exactly when its own recorded lateness is within the
// slack; and the late paths did run.
void expectConsistent(const Outcome& r, std::int64_t frames) {
  const ExecutiveStats& s = r.stats;
  EXPECT_EQ(s.frames + s.frames_skipped, frames);
  EXPECT_EQ(s.triggers, r.events.size());
  EXPECT_EQ(s.triggers + s.invalid_skipped, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(s.invalidated, s.invalid_late + s.invalid_skipped);
  std::set<std::int64_t> fired;
  std::uint64_t late = 0;
  for (const auto& e : r.events) {
    fired.insert(e.frame);
    EXPECT_EQ(e.valid, lateness(e) <= kSlack) << "frame " << e.frame << ", " << lateness(e);
    EXPECT_GE(lateness(e), 0);
    if (!e.valid) ++late;
  }
  EXPECT_EQ(static_cast<std::int64_t>(fired.size()), s.frames);
  EXPECT_EQ(late, s.invalid_late);
  EXPECT_GT(s.invalid_late, 0u);
  std::printf("%lld frames, %lld skipped; %llu triggers fired, %llu late\n",
              static_cast<long long>(s.frames), static_cast<long long>(s.frames_skipped),
              static_cast<unsigned long long>(s.triggers),
              static_cast<unsigned long long>(s.invalid_late));
}

TEST(Executive, SeededRandomLatency) {
  // 5 us + an exponential tail of 30 us mean: some triggers beyond the slack (357 of 3000 with
  // this seed; the distribution gives about 11.5 %); no draw reaches a frame (the tail would
  // need 550 means).
  RandomWakeLatency lat(42, microseconds(5), microseconds(30), milliseconds(40));
  const Outcome r = runWith(lat, 3000);
  expectConsistent(r, 3000);
  EXPECT_EQ(r.stats.frames_skipped, 0);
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
  auto lat = HistogramWakeLatency::fromText(text, path, 9);
  ASSERT_TRUE(lat) << lat.error();
  const Outcome r = runWith(*lat, 20000);
  expectConsistent(r, 20000);
  // One draw in 10,000 is 20 ms, and a run of 20,000 frames takes about 38,000 draws; a stall on
  // a frame's start wait skips that frame (one on a trigger's wait keeps it, late). With this
  // seed: 1 frame skipped.
  EXPECT_GT(r.stats.frames_skipped, 0);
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
