#pragma once
// What the stages above the unit (calibration through RigPlaneCapture, scanning, the display)
// need of a unit, whichever devices it runs on: its description, its plan, running another plan
// of the same shape through the executive with the run's hooks bound, and whether its captures
// carry the cameras' pixels. SimUnit (the simulated office) and HardwareUnit (the real drivers,
// or hw/sim's protocol-level devices behind them) both implement it, so one stage's code runs
// on either.
#include <cstdint>
#include <expected>
#include <string>

#include "hw/unit_description.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit {

struct RunHooks;  // sim_unit.hpp

class PlanRunner {
 public:
  virtual ~PlanRunner() = default;
  virtual const hw::UnitDescription& unit() const = 0;
  // The unit's own plan (the shape every runPlan plan must have).
  virtual const sched::SlotPlan& plan() const = 0;
  // Runs `frames` frames of `plan` (same projectors, cameras and slots per frame as plan()),
  // from its frame 0, with the hooks bound; the unit's frame count goes on across runs.
  virtual std::expected<void, std::string> runPlan(const sched::SlotPlan& plan, std::int64_t frames,
                                                   const RunHooks& hooks) = 0;
  // Whether MatchedCapture::image holds the camera's pixels (false: timing-only runs).
  virtual bool capturesImages() const = 0;
};

// Whether `plan` has the shape runPlan needs: frames, and the projectors, cameras and slots per
// frame of the unit's own plan (the error names both shapes).
std::expected<void, std::string> checkPlanShape(const sched::SlotPlan& plan,
                                                const sched::SlotPlan& unit_plan);

}  // namespace procam::unit
