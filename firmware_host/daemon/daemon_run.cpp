#include "firmware_host/daemon/daemon_run.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "firmware_host/cli/args.hpp"
#include "hw/unit_description.hpp"
#include "sched/executive.hpp"
#include "sched/frame_grid.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"

namespace procam::host {
namespace {

void printProgress(std::int64_t frame, std::int64_t frames) {
  std::fprintf(stderr, "\rprocamd: simulated frame %lld of %lld (%3.0f%%)",
               static_cast<long long>(frame), static_cast<long long>(frames),
               100.0 * static_cast<double>(frame) / static_cast<double>(frames));
  if (frame >= frames) std::fputc('\n', stderr);
}

}  // namespace

int runDaemon(const DaemonOptions& o) {
  auto unit = hw::loadUnitFile(o.unit_file);
  if (!unit) {
    std::fprintf(stderr, "procamd: %s\n", unit.error().c_str());
    return cli::kExitBadInput;
  }
  auto plan = sched::buildPlan(unit->plan, unit->timing);
  if (!plan) {
    std::fprintf(stderr, "procamd: %s: plan: %s\n", o.unit_file.c_str(), plan.error().c_str());
    return cli::kExitBadInput;
  }
  const auto violations = sched::validatePlan(*plan, unit->timing);
  std::printf("unit %s (%s): %zu projector(s), %zu camera(s), plan '%s' of %zu frame(s)\n",
              unit->name.c_str(), o.unit_file.c_str(), unit->projectors.size(),
              unit->cameras.size(), std::string(sched::planKindName(plan->kind)).c_str(),
              plan->frames.size());
  if (!violations.empty()) {
    std::fprintf(stderr, "procamd: %s: the plan breaks %zu timing rule(s):\n", o.unit_file.c_str(),
                 violations.size());
    for (const auto& v : violations) std::fprintf(stderr, "  %s\n", v.describe().c_str());
    return cli::kExitFailure;
  }
  std::unique_ptr<sched::WakeLatency> latency;
  if (!o.latency_histogram.empty()) {
    auto h = sched::HistogramWakeLatency::fromFile(o.latency_histogram, o.seed);
    if (!h) {
      std::fprintf(stderr, "procamd: --latency-histogram: %s\n", h.error().c_str());
      return cli::kExitBadInput;
    }
    latency = std::make_unique<sched::HistogramWakeLatency>(std::move(*h));
  }

  sched::ExecutiveConfig cfg;
  cfg.unit = unit->timing;
  cfg.plan = std::move(*plan);
  cfg.lock = unit->lock;
  cfg.realtime = unit->realtime;
  cfg.injected_latency = latency.get();
  const sched::Nanos period = sched::framePeriodForRate(unit->timing.frame_rate_hz);
  // Nearest whole frame: 10 s at 60 Hz is 600 frames although 600 * 16,666,667 ns > 10 s.
  const std::int64_t frames =
      std::max<std::int64_t>(1, (o.duration.count() + period.count() / 2) / period.count());

  sched::SimulatedClock clock;
  sched::Executive exec(clock, std::move(cfg), nullptr);
  if (o.progress) {
    const std::int64_t every = std::max<std::int64_t>(frames / 100, 1);
    // The diagnostics task runs off the real-time thread: the right place for a progress line.
    auto bound = exec.bind("diagnostics", [&](const sched::TaskContext& ctx) {
      if (ctx.frame % every == 0) printProgress(ctx.frame, frames);
    });
    // A unit file without a diagnostics task runs without the progress line, as it always has.
    if (!bound) std::fprintf(stderr, "procamd: no progress line: %s\n", bound.error().c_str());
  }
  std::printf("running %lld frames (%.3f s simulated) on the simulated clock\n",
              static_cast<long long>(frames), static_cast<double>(frames * period.count()) / 1e9);
  exec.run(frames);
  if (o.progress) printProgress(frames, frames);
  std::fputs(exec.stats().report().c_str(), stdout);
  return cli::kExitOk;
}

}  // namespace procam::host
