#pragma once
// The text form of a slot plan that `procam plan` and procamd print: a table with one row per
// frame of the cycle per projector (one compact code per slot) and a trigger row per frame, its
// legend, the summary line, and the validator's findings.
#include <string>
#include <vector>

#include "sched/plan_validator.hpp"
#include "sched/slot_plan.hpp"
#include "sched/unit_timing.hpp"

namespace procam::host {

// D display (with its LED letter when `colour`: Dr, Dg, Db, Dw), Pn pattern n, Cn its
// complement, W white, B black, - dark.
std::string slotCode(const sched::Slot& slot, bool colour);

// Header line, the table and its legend. Names of projectors and cameras come from `unit`.
std::string formatPlanTable(const sched::SlotPlan& plan, const sched::UnitTiming& unit);

// One line: display light fraction, pattern slots a second, captures a second per camera, full
// code sets a second.
std::string formatPlanSummary(const sched::SlotPlan& plan, const sched::UnitTiming& unit);

// "plan valid: ..." or a count line followed by every violation, one a line.
std::string formatViolations(const std::vector<sched::Violation>& violations);

}  // namespace procam::host
