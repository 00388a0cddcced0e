#include "firmware_host/unit/unit_task_table.hpp"

#include <algorithm>

namespace procam::unit {

std::expected<UnitTaskNames, std::string> unitTaskNames(const hw::UnitDescription& unit) {
  const auto& tasks = unit.timing.tasks;
  const auto has = [&](const std::string& name) {
    return std::any_of(tasks.begin(), tasks.end(), [&](const auto& t) { return t.name == name; });
  };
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
  return n;
}

}  // namespace procam::unit
