#include "firmware_host/unit/unit_task_table.hpp"

#include <algorithm>

namespace procam::unit {

std::expected<UnitTaskNames, std::string> unitTaskNames(const hw::UnitDescription& unit) {
  const auto& tasks = unit.timing.tasks;
  const auto find = [&](const std::string& name) {
    return std::find_if(tasks.begin(), tasks.end(), [&](const auto& t) { return t.name == name; });
  };
  const auto has = [&](const std::string& name) { return find(name) != tasks.end(); };
  UnitTaskNames n;
  if (!has(n.present))
    for (const auto& t : tasks)
      if (t.thread == sched::TaskThread::Realtime && t.essential) {
        n.present = t.name;
        break;
      }
  if (!has(n.capture) || !has(n.present))
    return std::unexpected(unit.source_file +
                           ": tasks: expected a 'capture' task and a 'present' task (or an "
                           "essential real-time one): the tasks the unit binds");
  n.diagnostics = has("diagnostics");
  n.decode = has("decode");
  if (const auto r = find("render"); r != tasks.end()) {
    if (r->thread != sched::TaskThread::Worker)
      return std::unexpected(unit.source_file +
                             ": tasks: render: thread 'realtime': expected 'worker' (it draws "
                             "the display's frames; the real-time thread only hands them over)");
    n.render = r->name;
  }
  return n;
}

void RenderTask::operator()(const sched::TaskContext& ctx) {
  const std::int64_t last = ctx.frame + kAhead;
  std::int64_t f = std::max(next_ < 0 ? ctx.frame + 1 : next_, ctx.frame + 1);
  for (; f <= last; ++f) {
    // The start from the release's own frame start: the grid is the real-time thread's, and
    // the frame lock re-anchors it only by its phase error, far under what a gaze needs.
    RenderRequest r{base_ + f, &plan_->frame(f), ctx.release + period_ * (f - ctx.frame)};
    on_render_(r);
  }
  next_ = last + 1;
}

void TaskBinder::bind(const std::string& task, sched::TaskFn fn) {
  if (auto r = executive_.bind(task, std::move(fn)); !r && error_.empty())
    error_ = "task '" + task + "': " + r.error();
}

}  // namespace procam::unit
