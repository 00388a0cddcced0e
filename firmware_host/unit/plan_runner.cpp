#include "firmware_host/unit/plan_runner.hpp"

namespace procam::unit {

std::expected<void, std::string> checkPlanShape(const sched::SlotPlan& plan,
                                                const sched::SlotPlan& u) {
  if (!plan.frames.empty() && plan.projectors == u.projectors && plan.cameras == u.cameras &&
      plan.slots_per_frame == u.slots_per_frame)
    return {};
  return std::unexpected("runPlan: a plan of " + std::to_string(plan.frames.size()) +
                         " frame(s), " + std::to_string(plan.projectors) + " projector(s), " +
                         std::to_string(plan.cameras) + " camera(s), " +
                         std::to_string(plan.slots_per_frame) + " slots: expected frames and " +
                         std::to_string(u.projectors) + ", " + std::to_string(u.cameras) + ", " +
                         std::to_string(u.slots_per_frame) + " as the unit's plan");
}

}  // namespace procam::unit
