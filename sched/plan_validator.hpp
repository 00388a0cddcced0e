#pragma once
// Checks a slot plan against a unit's timing facts (invariants I1-I7 of DESIGN.md) and reports
// every violation at once, each with its rule, frame, slot and the numbers involved.
#include <cstdint>
#include <string>
#include <vector>

#include "sched/slot_plan.hpp"
#include "sched/unit_timing.hpp"

namespace procam::sched {

struct Violation {
  std::string rule;         // "I2".."I7"
  std::int64_t frame = -1;  // frame of the plan's cycle, -1 when not about one frame
  int slot = -1;
  int projector = -1;
  int camera = -1;
  std::string message;  // the numbers and what was expected

  std::string describe() const;
};

std::vector<Violation> validatePlan(const SlotPlan& plan, const UnitTiming& unit);

// The slack a trigger has after validation: how late the host may fire it and still keep the
// exposure inside the slot (I8 uses it at run time). Negative when the plan already violates I4.
Nanos triggerSlack(const CaptureTrigger& t, Nanos slot_duration, const CameraTiming& camera);

}  // namespace procam::sched
