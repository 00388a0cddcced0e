// Costs on the paths that run often: the trigger sink's fire() (the real-time thread's share of a
// camera trigger, with a line write that does nothing), frame matching, DLPC350 message encoding,
// and a whole plan programmed into the simulated controller.
#include <benchmark/benchmark.h>

#include "drivers/dlpc350.hpp"
#include "drivers/dlpc350_protocol.hpp"
#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "hw/sim/sim_dlpc350.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/simulated_clock.hpp"
#include "tests/drivers/dlpc350_test_plans.hpp"

namespace procam::drivers {
namespace {

class NullOutputs final : public GpioOutputs {
 public:
  LineStatus set(std::uint64_t v) noexcept override {
    benchmark::DoNotOptimize(v);
    return {};
  }
  std::size_t size() const override { return 4; }
  std::string describe() const override { return "null"; }
};

void BM_TriggerSinkFire(benchmark::State& state) {
  sched::MonotonicClock clock;
  GpioTriggerSink sink(clock, std::make_unique<NullOutputs>(), {{0, sched::Nanos(5'000)}});
  sched::TriggerEvent ev;
  sched::TriggerEvent out;
  for (auto _ : state) {
    sink.fire(ev);
    while (sink.nextFired(&out)) {
    }
  }
}
BENCHMARK(BM_TriggerSinkFire);

void BM_FrameMatch(benchmark::State& state) {
  FrameMatcher m(0, MatchConfig{sched::Nanos(10'000), sched::Nanos(20'000), sched::Nanos(5'000),
                                sched::Nanos(400'000), sched::Nanos(0)});
  std::int64_t t = 0;
  CapturedFrame f;
  f.monotonic = true;
  f.source = TimestampSource::StartOfExposure;
  for (auto _ : state) {
    sched::TriggerEvent e;
    e.fired = sched::atNanos(t);
    m.addTrigger(e);
    f.timestamp = sched::atNanos(t + 15'000);
    benchmark::DoNotOptimize(m.match(f));
    t += 694'444;
  }
}
BENCHMARK(BM_FrameMatch);

void BM_EncodeLutMessage(benchmark::State& state) {
  std::vector<std::uint8_t> p(72, 0x5A);
  std::uint8_t seq = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(dlpc350::encodeMessage(false, ++seq, dlpc350::kMailboxData, p));
}
BENCHMARK(BM_EncodeLutMessage);

void BM_ProgramPlanOnSimulatedController(benchmark::State& state) {
  sched::SimulatedClock clock;
  hw::sim::SimDlpc350Config cfg;
  cfg.validation_time = sched::Nanos(0);
  hw::sim::SimDlpc350 sim(clock, cfg);
  Dlpc350 dlp(sim.port(), clock);
  const sched::SlotPlan plan = testing::hiddenPlan();
  for (auto _ : state) {
    auto r = dlp.programPlan(plan, 0, SequenceTiming{});
    if (!r) state.SkipWithError(r.error().message.c_str());
    sim.clearLog();
  }
}
BENCHMARK(BM_ProgramPlanOnSimulatedController);

}  // namespace
}  // namespace procam::drivers
