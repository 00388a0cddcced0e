// Benchmarks of issue 2: simulated executive throughput (goal >= 20,000 simulated frames per wall
// second on one core, default task table as no-ops), and real-clock wake latency at the 694 us
// slot period (compare with cyclictest in the same run: see README "Performance").
#include <benchmark/benchmark.h>

#include "sched/executive.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_loop.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

void BM_SimulatedExecutiveFrames(benchmark::State& state) {
  ExecutiveConfig cfg;
  cfg.unit = test::testUnit(1, 2);
  cfg.plan = buildPlan(test::request(PlanKind::Hidden1998, 10), cfg.unit).value();
  const std::int64_t frames = state.range(0);
  for (auto _ : state) {
    SimulatedClock clock;
    RecordingTriggerSink sink(16);
    Executive exec(clock, cfg, &sink);
    exec.run(frames);
    benchmark::DoNotOptimize(exec.stats().frames);
  }
  state.counters["sim_frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimulatedExecutiveFrames)->Arg(20'000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MonotonicWakeLoop694us(benchmark::State& state) {
  MonotonicClock clock;
  LatencyHistogram h;
  for (auto _ : state) runWakeLoop(clock, Nanos(694'444), state.range(0), h);
  state.counters["avg_us"] = h.averageUs();
  state.counters["p99_us"] = h.percentileUs(0.99);
  state.counters["max_us"] = h.maxUs();
}
BENCHMARK(BM_MonotonicWakeLoop694us)
    ->Arg(5000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace procam::sched
