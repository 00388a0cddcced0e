#include "firmware_host/daemon/daemon_run.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/logging/progress.hpp"
#include "hw/unit_description.hpp"
#include "sched/cost_profile.hpp"
#include "sched/executive.hpp"
#include "sched/frame_grid.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"
#include "vision/atomic_file.hpp"
#include "vision/input_file.hpp"
#include "vision/input_limits.hpp"

namespace procam::host {
namespace {

void printProgress(std::int64_t frame, std::int64_t frames) {
  logging::progress("",
                    fmt::format("simulated frame {} of {} ({:3.0f}%)", frame, frames,
                                100.0 * static_cast<double>(frame) / static_cast<double>(frames)));
  if (frame >= frames) logging::endProgress();
}

}  // namespace

int runDaemon(const DaemonOptions& o) {
  auto unit = hw::loadUnitFile(o.unit_file);
  if (!unit) {
    spdlog::error("{}", unit.error());
    return cli::kExitBadInput;
  }
  // Every input is read before anything is printed: a bad one is the run's only line.
  std::unique_ptr<sched::WakeLatency> latency;
  if (!o.latency_histogram.empty()) {
    auto text = vision::readInputFile(o.latency_histogram, vision::InputKind::kSmallText,
                                      "a cyclictest histogram (text of at most " +
                                          vision::byteSize(vision::kMaxSmallTextBytes) + ")");
    if (!text) {
      spdlog::error("--latency-histogram: {}", text.error());
      return cli::kExitBadInput;
    }
    auto h = sched::HistogramWakeLatency::fromText(*text, o.latency_histogram, o.seed);
    if (!h) {
      spdlog::error("--latency-histogram: {}", h.error());
      return cli::kExitBadInput;
    }
    latency = std::make_unique<sched::HistogramWakeLatency>(std::move(*h));
  }

  auto plan = sched::buildPlan(unit->plan, unit->timing);
  if (!plan) {
    spdlog::error("{}: plan: {}", o.unit_file, plan.error());
    return cli::kExitBadInput;
  }
  const auto violations = sched::validatePlan(*plan, unit->timing);
  std::printf("unit %s (%s): %zu projector(s), %zu camera(s), plan '%s' of %zu frame(s)\n",
              unit->name.c_str(), o.unit_file.c_str(), unit->projectors.size(),
              unit->cameras.size(), std::string(sched::planKindName(plan->kind)).c_str(),
              plan->frames.size());
  if (!violations.empty()) {
    // One message, a rule a line: one journal entry, the text it always was on a terminal.
    std::string message =
        fmt::format("{}: the plan breaks {} timing rule(s):", o.unit_file, violations.size());
    for (const auto& v : violations) message += "\n  " + v.describe();
    spdlog::error("{}", message);
    return cli::kExitFailure;
  }
  sched::ExecutiveConfig cfg;
  cfg.unit = unit->timing;
  cfg.plan = std::move(*plan);
  cfg.lock = unit->lock;
  cfg.realtime = unit->realtime;
  cfg.injected_latency = latency.get();
  cfg.costs = o.costs;
  cfg.cost_seed = o.seed;
  const sched::Nanos period = sched::framePeriodForRate(unit->timing.frame_rate_hz);
  // Nearest whole frame: 10 s at 60 Hz is 600 frames although 600 * 16,666,667 ns > 10 s.
  const std::int64_t frames =
      std::max<std::int64_t>(1, (o.duration.count() + period.count() / 2) / period.count());

  sched::SimulatedClockOptions clock_options = o.clock;
  clock_options.cpu_scale = unit->target.cpu_scale;  // the machine the figures stand for
  clock_options.gpu_scale = unit->target.gpu_scale;
  std::unique_ptr<sched::Clock> clock;
  if (o.real_time) {
    clock = std::make_unique<sched::MonotonicClock>();
    // Frame 0 two whole periods from now, as a unit's first run starts.
    cfg.epoch =
        sched::atNanos((sched::toNanos(clock->now()) / period.count() + 2) * period.count());
    cfg.realtime.fifo = true;  // where permitted; the executive warns and goes on where not
  } else {
    clock = std::make_unique<sched::SimulatedClock>(sched::TimePoint{}, clock_options);
  }
  sched::Executive exec(*clock, std::move(cfg), nullptr);
  // A progress line on a terminal only, as it always was: the run takes seconds, a pipe or the
  // journal is better without its frame count.
  const bool progress = o.progress && logging::progressDrawn();
  if (progress) {
    const std::int64_t every = std::max<std::int64_t>(frames / 100, 1);
    // The diagnostics task runs off the real-time thread: the right place for a progress line.
    auto bound = exec.bind("diagnostics", [&](const sched::TaskContext& ctx) {
      if (ctx.frame % every == 0) printProgress(ctx.frame, frames);
    });
    // A unit file without a diagnostics task runs without the progress line, as it always has.
    if (!bound) spdlog::warn("no progress line: {}", bound.error());
  }
  const std::string cost =
      o.real_time ? "monotonic (this machine's clock, in real time)"
      : o.clock.cost == sched::ClockCost::Charged
          ? fmt::format("charged (work costs its CPU time, x{:.2f} for the target, {})",
                        clock_options.cpu_scale, unit->target.name)
      : o.clock.cost == sched::ClockCost::Modelled
          ? "modelled (each task run costs what the cost profile draws: the same trace from the "
            "same seed and profile)"
          : "free (work costs nothing: the same trace every run)";
  std::printf("running %lld frames (%.3f s%s) on the %s clock, %s\n",
              static_cast<long long>(frames), static_cast<double>(frames * period.count()) / 1e9,
              o.real_time ? " in real time" : " simulated", o.real_time ? "host's" : "simulated",
              cost.c_str());
  exec.run(frames);
  if (progress) printProgress(frames, frames);
  if (!o.record_costs.empty()) {
    const auto text = sched::CostProfile::fromStats(exec.stats().tasks).text();
    if (auto w = vision::writeBytesAtomically(o.record_costs, text); !w) {
      spdlog::error("--record-costs: {}", w.error());
      return cli::kExitFailure;
    }
  }
  std::fputs(exec.stats().report().c_str(), stdout);
  return cli::kExitOk;
}

std::expected<sched::CostProfile, std::string> readCostProfile(const std::string& path) {
  auto text = vision::readInputFile(path, vision::InputKind::kSmallText,
                                    "a cost profile file (as --record-costs writes it)");
  if (!text) return std::unexpected(text.error());
  return sched::CostProfile::parse(*text, path);
}

}  // namespace procam::host
