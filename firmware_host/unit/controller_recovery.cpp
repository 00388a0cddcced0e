#include "firmware_host/unit/controller_recovery.hpp"

namespace procam::unit {

void pollController(drivers::ProjectorController& controller, bool& lost, int projector,
                    const ControllerSequence& sequence, UnitStats& stats) {
  auto s = controller.status();
  if (!s) {
    ++stats.usb_errors;
    lost = true;
    return;
  }
  if (!lost) return;
  lost = false;
  // Back on the bus; a controller that kept running was only unreachable for a while.
  if (s->running) return;
  // After a power cycle its sequence is gone: program and start it again.
  drivers::SequenceTiming t = sequence.timing;
  t.plane_exposure =
      sequence.unit.timing.projectors[static_cast<std::size_t>(projector)].plane_exposure;
  auto pr = controller.programPlan(sequence.plan, projector, t);
  if (pr) pr = controller.start();
  if (!pr) {
    ++stats.usb_errors;
    lost = true;
    return;
  }
  ++stats.controller_reprograms;
}

}  // namespace procam::unit
