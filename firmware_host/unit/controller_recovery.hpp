#pragma once
// The diagnostics task's look at the unit's projector controllers, shared by the simulated unit
// (sim_unit.cpp, the real driver on a simulated DLPC350) and the hardware unit
// (hardware_unit.cpp, the real driver on the USB bus): one status poll per controller; a failed
// poll counts as a USB error and marks the controller lost; when a lost controller answers again
// with its sequence stopped (a power cycle forgets it), the plan's sequence is programmed into it
// again and started. The unit's frame timing never waits for this: it runs in a worker task.
#include "drivers/projector_controller.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "hw/unit_description.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit {

// What reprogramming projector `projector` needs: the unit's plan, its description (the
// projector's plane exposure) and the sequence timing the unit started the controllers with.
struct ControllerSequence {
  const sched::SlotPlan& plan;
  const hw::UnitDescription& unit;
  const drivers::SequenceTiming& timing;
};

// One poll of `controller` (projector `projector`); `lost` is the caller's record of that
// controller between polls. Adds to stats.usb_errors (a failed poll or a failed reprogramming)
// and stats.controller_reprograms (a sequence programmed and started again).
void pollController(drivers::ProjectorController& controller, bool& lost, int projector,
                    const ControllerSequence& sequence, UnitStats& stats);

}  // namespace procam::unit
