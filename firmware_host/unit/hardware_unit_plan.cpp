// HardwareUnit as a PlanRunner (plan_runner.hpp): another plan of the unit's shape run through
// the same executive and task table, for calibration and scanning (RigPlaneCapture). Kept apart
// from hardware_unit.cpp, which runs the unit's own plan.
#include <string>

#include "firmware_host/unit/hardware_unit_impl.hpp"

namespace procam::unit {
namespace {

// Programs every USB controller with projector j's sequence of `plan` and starts it. A DLPC350
// takes the LEDs of each slot from its sequence, so a plan whose planes light other LEDs than
// the unit's (calibration planes are white in every slot) needs its own sequence.
std::expected<void, std::string> programControllers(HardwareUnit::Impl& u,
                                                    const sched::SlotPlan& plan) {
  for (std::size_t j = 0; j < u.controllers.size(); ++j) {
    auto& r = u.controllers[j];
    if (!r.driver || r.lost) continue;  // a lost one is reprogrammed by diagnostics on return
    drivers::SequenceTiming t = u.sequence_timing;
    t.plane_exposure = u.unit.timing.projectors[j].plane_exposure;
    auto done = r.driver->programPlan(plan, static_cast<int>(j), t);
    if (done) done = r.driver->start();
    if (!done)
      return std::unexpected("projector " + u.unit.projectors[j].name + ": " +
                             done.error().message);
  }
  return {};
}

}  // namespace

std::expected<void, std::string> HardwareUnit::runPlan(const sched::SlotPlan& plan,
                                                       std::int64_t frames, const RunHooks& hooks) {
  if (auto shape = checkPlanShape(plan, impl_->plan); !shape) return shape;
  if (auto r = programControllers(*impl_, plan); !r)
    return std::unexpected("runPlan: " + r.error());
  auto ran = impl_->loop->execute(plan, frames, hooks);
  // The unit's own sequence again, whatever the run gave: the next run() shows the unit's plan.
  if (auto r = programControllers(*impl_, impl_->plan); !r && ran)
    return std::unexpected("runPlan: restoring the unit's sequence: " + r.error());
  return ran;
}

bool HardwareUnit::capturesImages() const {
  return impl_->opt.keep_images;
}

}  // namespace procam::unit
