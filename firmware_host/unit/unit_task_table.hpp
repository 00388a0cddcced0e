#pragma once
// Which tasks of a unit's task table the unit binds, the same for the simulated unit and the
// hardware unit: "capture" (drain fired triggers, dequeue and match camera frames), the display
// hand-off ("present", else the table's first essential real-time task) and, when listed,
// "diagnostics" (controller health, counters). The other tasks (decode, triangulate, model,
// render) keep their budgets in the plan's timing and run as the modes bind them.
#include <expected>
#include <string>

#include "hw/unit_description.hpp"

namespace procam::unit {

struct UnitTaskNames {
  std::string capture = "capture";
  std::string present = "present";
  bool diagnostics = false;  // the table has a "diagnostics" task
};

// Refuses a table without a capture task or a display hand-off, naming the unit file.
std::expected<UnitTaskNames, std::string> unitTaskNames(const hw::UnitDescription& unit);

}  // namespace procam::unit
