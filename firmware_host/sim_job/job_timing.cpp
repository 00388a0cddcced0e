// The timing section of the report: the plan's invariants, the run-time counters of everything
// the unit ran, the slot timeline and the wake-latency histogram.
#include <algorithm>
#include <cstdio>

#include "firmware_host/daemon/report_figures.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "sched/plan_validator.hpp"

namespace procam::host {

double JobContext::wallSeconds() const {
  return static_cast<double>((wall.now() - started).count()) / 1e9;
}

void JobContext::absorbRun(const sched::ExecutiveStats& run) {
  wake.merge(run.wake);
  ++runs;
  for (const auto& t : run.tasks) {
    auto it = std::find_if(tasks.begin(), tasks.end(),
                           [&](const sched::TaskStats& s) { return s.name == t.name; });
    if (it == tasks.end()) {
      tasks.push_back(t);
      continue;
    }
    it->merge(t);
  }
}

namespace {

// What a charged run's figures stand for (the unit file's target section).
std::string targetText(const hw::TargetDescription& t) {
  char line[160];
  std::snprintf(line, sizeof line,
                "charged clock: each run costs the time its work took, CPU x%.2f and GPU x%.2f "
                "for the target, ",
                t.cpu_scale, t.gpu_scale);
  return line + t.name + (t.source.empty() ? std::string() : " (" + t.source + ")");
}

}  // namespace

std::expected<void, std::string> reportTiming(JobContext& c) {
  const auto& plan = c.unit->plan();
  const auto violations = sched::validatePlan(plan, c.unit_desc.timing);
  const auto s = c.unit->stats();
  std::string md;
  char line[512];
  std::snprintf(
      line, sizeof line, "Plan '%s', %zu frame(s) a cycle: %s.\n\n",
      std::string(sched::planKindName(plan.kind)).c_str(), plan.frames.size(),
      violations.empty() ? "all timing invariants (I1-I7) hold" : "TIMING INVARIANTS BROKEN");
  md += line;
  for (const auto& v : violations) md += "- " + v.describe() + "\n";
  std::snprintf(line, sizeof line,
                "Everything the unit ran (calibrate, scan, display): %lld frames in %lld "
                "executive runs; %llu triggers, %llu late, %llu skipped; %lld frames skipped by a "
                "late real-time thread.\n\n",
                static_cast<long long>(s.frames), static_cast<long long>(s.runs),
                static_cast<unsigned long long>(s.triggers),
                static_cast<unsigned long long>(s.triggers_late),
                static_cast<unsigned long long>(s.triggers_skipped),
                static_cast<long long>(s.frames_skipped));
  md += line;
  std::snprintf(line, sizeof line,
                "Display: %llu projector frames presented, %llu repeated because none was ready "
                "(display frames missed: %llu), %llu refused by an absent projector.\n\n"
                "Captures: %llu, %llu valid; invalid: %llu before lock, %llu late, %llu "
                "unmatched; %llu missed triggers, %llu sequence drops.\n\n",
                static_cast<unsigned long long>(s.presents),
                static_cast<unsigned long long>(s.present_repeats),
                static_cast<unsigned long long>(s.present_repeats),
                static_cast<unsigned long long>(s.present_refused),
                static_cast<unsigned long long>(s.captures),
                static_cast<unsigned long long>(s.captures_valid),
                static_cast<unsigned long long>(s.invalid_unlocked),
                static_cast<unsigned long long>(s.invalid_late),
                static_cast<unsigned long long>(s.invalid_unmatched),
                static_cast<unsigned long long>(s.missed_triggers),
                static_cast<unsigned long long>(s.sequence_drops));
  md += line;
  if (!c.tasks.empty()) {
    md += std::string("Tasks of the display stage's runs (") +
          (c.options.clock.cost == sched::ClockCost::Charged ? targetText(c.unit_desc.target)
           : c.options.clock.cost == sched::ClockCost::Modelled
               ? std::string("modelled clock: each task run costs what the cost profile draws "
                             "for its task; the drawing and model lanes' work costs nothing")
               : std::string("free clock: work costs nothing, so run times are the waits inside "
                             "a task")) +
          "):\n\n| task | runs | overruns | slips | deferred | p50 (us) | p99 (us) | max (us) | "
          "budget (us) |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& t : c.tasks) {
      std::snprintf(
          line, sizeof line, "| %s | %llu | %llu | %llu | %llu | %.1f | %.1f | %.1f | %.0f |\n",
          t.name.c_str(), static_cast<unsigned long long>(t.runs),
          static_cast<unsigned long long>(t.overruns), static_cast<unsigned long long>(t.slips),
          static_cast<unsigned long long>(t.deferred), t.run_times.percentileUs(0.5),
          t.run_times.percentileUs(0.99), static_cast<double>(t.max.count()) / 1e3,
          static_cast<double>(t.budget.count()) / 1e3);
      md += line;
    }
  }
  md += "\nWake latency of the real-time thread (display stage): " + c.wake.summary() + "\n";
  c.report.section("Timing", md);
  if (auto r = c.report.picture(c.out, "slot_timeline.png",
                                drawSlotTimeline(plan, c.unit_desc.timing, 4),
                                "The first four frames of the plan: slots by role, camera "
                                "exposures in green");
      !r)
    return r;
  return c.report.picture(c.out, "latency_histogram.png", drawLatencyHistogram(c.wake),
                          "Wake latency of the real-time thread");
}

}  // namespace procam::host
