#pragma once
// Which tasks of a unit's task table the unit binds, the same for the simulated unit and the
// hardware unit: "capture" (drain fired triggers, dequeue and match camera frames), the display
// hand-off ("present", else the table's first essential real-time task), "render" when listed
// and the run has a render hook (RenderTask below: the display's frames, made ahead of the
// present task), "decode" when listed and the run has a decode hook (the captures the capture
// task queued), and, when listed, "diagnostics" (controller health, counters). The other tasks
// (triangulate, model) keep their budgets in the plan's timing and run as the modes bind them.
#include <cstdint>
#include <expected>
#include <functional>
#include <string>

#include "firmware_host/unit/unit_types.hpp"
#include "hw/unit_description.hpp"
#include "sched/executive.hpp"

namespace procam::unit {

struct UnitTaskNames {
  std::string capture = "capture";
  std::string present = "present";
  bool diagnostics = false;  // the table has a "diagnostics" task
  bool decode = false;       // the table has a "decode" task
  std::string render;        // "render" when the table has that worker task, else ""
};

// Refuses a table without a capture task or a display hand-off, naming the unit file, and a
// "render" task on the real-time thread (it draws: DESIGN.md keeps the real-time thread to
// triggers, scanout hand-off and dispatch).
std::expected<UnitTaskNames, std::string> unitTaskNames(const hw::UnitDescription& unit);

// Binds a run's tasks to the executive and keeps the first refusal (a task name the unit's table
// lacks), so the run returns it instead of running with a task left a no-op.
class TaskBinder {
 public:
  explicit TaskBinder(sched::Executive& executive) : executive_(executive) {}
  void bind(const std::string& task, sched::TaskFn fn);
  // Empty when every bind succeeded.
  const std::string& error() const { return error_; }

 private:
  sched::Executive& executive_;
  std::string error_;
};

// The render task's body for one run, bound the same way by both units. Released in the run's
// frame f (unit frame base + f), it asks for unit frame base + f + 2: the present task of frame
// f + 1 hands that frame over, so a render has a whole frame period, never only the part of
// frame f left after its triggers. Frames not asked for yet up to there are asked for first, so
// the first release of a run also asks for base + f + 1 (the present task of frame f hands it
// over) and a release after skipped frames catches up. On the lockstep simulated clock the
// worker runs while the real-time thread sleeps for the next frame or trigger, so a frame is
// always finished before the present task that takes it.
class RenderTask {
 public:
  RenderTask(std::function<void(const RenderRequest&)> on_render, const sched::SlotPlan& plan,
             std::int64_t base, sched::Nanos period)
      : on_render_(std::move(on_render)), plan_(&plan), base_(base), period_(period) {}
  void operator()(const sched::TaskContext& ctx);

  static constexpr std::int64_t kAhead = 2;  // frames between the release and the frame made

 private:
  std::function<void(const RenderRequest&)> on_render_;
  const sched::SlotPlan* plan_;  // the run's plan (its frame 0 is the run's first frame)
  std::int64_t base_;            // the unit frame of the run's frame 0
  sched::Nanos period_;
  std::int64_t next_ = -1;  // the next run frame not asked for (-1: none asked yet)
};

}  // namespace procam::unit
