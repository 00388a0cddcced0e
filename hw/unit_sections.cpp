#include <algorithm>
#include <cctype>

#include "hw/unit_description_sections.hpp"
#include "sched/frame_grid.hpp"

namespace procam::hw {
double framePeriodMicros(const sched::UnitTiming& t) {
  return static_cast<double>(sched::framePeriodForRate(t.frame_rate_hz).count()) / 1e3;
}

double slotMicros(const sched::UnitTiming& t) {
  const auto period = sched::framePeriodForRate(t.frame_rate_hz).count();
  return static_cast<double>(period / std::max(t.slots_per_frame, 1)) / 1e3;
}

void readTiming(MapReader& m, sched::UnitTiming& t) {
  m.number("frame_rate_hz", t.frame_rate_hz, 1, 1000);
  m.integer("slots_per_frame", t.slots_per_frame, 1, 64);
  m.micros("settle_us", t.settle, 0, slotMicros(t));
  m.integer("max_pair_gap_slots", t.max_pair_gap_slots, 1, std::max(1, t.slots_per_frame - 1));
  m.number("budget_headroom", t.budget_headroom, 0, 0.9);
  m.micros("max_realtime_task_us", t.max_realtime_task, 1, framePeriodMicros(t));
  m.integer("worker_threads", t.worker_threads, 1, 64);
  m.finish();
}

void readPlan(MapReader& m, const sched::UnitTiming& t, bool has_cameras, sched::PlanRequest& p) {
  std::string kind;
  if (m.choice("kind", kind, {"display", "hidden", "fast", "calibration"})) {
    if (auto parsed = sched::parsePlanKind(kind, p)) p = *parsed;
    if (p.kind != sched::PlanKind::DisplayOnly && !has_cameras)
      m.reject("kind", "display: the unit has no camera to capture codes with");
  }
  m.integer("code_patterns", p.code_patterns, 1, 32);
  m.boolean("references", p.references);
  std::string leds;
  if (m.string("display_leds", leds, "letters r, g, b or w (white), e.g. g or rgb")) {
    const bool letters = !leds.empty() && std::all_of(leds.begin(), leds.end(), [](char c) {
      return c == 'r' || c == 'g' || c == 'b' || c == 'w';
    });
    if (!letters || static_cast<int>(leds.size()) > t.slots_per_frame)
      m.reject("display_leds", "1 to " + std::to_string(t.slots_per_frame) +
                                   " letters r, g, b or w (white), e.g. g or rgb");
    else
      p.display_leds = leds;
  }
  m.integer("pair_slot", p.pair_slot, 0, t.slots_per_frame - 2);
  m.integer("fast_display_slots", p.fast_display_slots, 0, t.slots_per_frame - 2);
  m.finish();
}

void readViewer(MapReader& m, ViewerDescription& v) {
  m.boolean("tracked", v.tracked);
  m.numbers("position_m", v.position_m.data(), v.position_m.size(), -1000, 1000);
  m.finish();
}

void readFrameLock(MapReader& m, sched::FrameLockConfig& c) {
  m.number("max_rate_error_ppm", c.max_rate_error_ppm, 1, 10000);
  const bool phase = m.micros("locked_phase_error_us", c.locked_phase_error, 1, 1e6);
  m.integer("lock_after", c.lock_after, 1, 1000);
  const bool reject = m.micros("reject_beyond_us", c.reject_beyond, 1, 1e6);
  m.integer("relock_after", c.relock_after, 1, 1000);
  m.integer("holdover_after_frames", c.holdover_after_frames, 1, 1000);
  if ((phase || reject) && c.reject_beyond <= c.locked_phase_error)
    m.reject(reject ? "reject_beyond_us" : "locked_phase_error_us",
             "reject_beyond_us larger than locked_phase_error_us (" +
                 formatNumber(sched::toMicros(c.locked_phase_error)) + " us)");
  m.finish();
}

void readRealtime(MapReader& m, sched::RealtimeOptions& r) {
  m.boolean("lock_memory", r.lock_memory);
  m.boolean("fifo", r.fifo);
  m.integer("fifo_priority", r.fifo_priority, 1, 98);
  m.integer("cpu", r.cpu, -1, 1023);
  m.boolean("dma_latency", r.dma_latency);
  int kib = static_cast<int>(r.prefault_stack_bytes / 1024);
  if (m.integer("prefault_stack_kib", kib, 0, 65536))
    r.prefault_stack_bytes = static_cast<std::size_t>(kib) * 1024;
  m.finish();
}

void readTask(MapReader& m, sched::TaskSpec& task) {
  if (m.string("name", task.name, kNameExpected, true) && !isName(task.name))
    m.reject("name", kNameExpected);
  m.integer("period_frames", task.period_frames, 1, 3600);
  m.micros("budget_us", task.budget, 1, 1e6, true);
  m.integer("priority", task.priority, 0, 99);
  std::string thread;
  if (m.choice("thread", thread, {"realtime", "worker"}))
    task.thread = thread == "realtime" ? sched::TaskThread::Realtime : sched::TaskThread::Worker;
  m.boolean("essential", task.essential);
  m.finish();
}

void readTarget(MapReader& m, TargetDescription& t) {
  m.string("name", t.name, "a name for the target machine, e.g. \"a Cortex-A72 board\"");
  // A factor of 100 stands for a machine a hundred times slower: beyond it the simulation's
  // figures would be guesses.
  m.number("cpu_scale", t.cpu_scale, 0.01, 100);
  m.number("gpu_scale", t.gpu_scale, 0.01, 100);
  m.string("source", t.source, "where the scales came from (a benchmark, a datasheet)");
  m.finish();
}

void readSimulation(MapReader& m, const std::string& folder, SimulationDescription& s) {
  const std::string expected =
      "a path to an installation file (YAML), relative to the unit file's folder, e.g. "
      "../installations/office1998.yaml";
  std::string path;
  if (m.string("installation", path, expected)) {
    if (path.empty())
      m.reject("installation", expected);
    else
      s.installation = resolveIn(folder, path);
  }
  m.finish();
}

}  // namespace procam::hw
