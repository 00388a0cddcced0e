#pragma once
// The parts of the console's status that every backend over a unit of the simulated office fills
// the same way (SimUnitConsole, JobConsole): the executive's figures and the problems they show,
// the unit's devices and what drives each, the projector controllers' USB errors.
#include <cstdint>
#include <functional>
#include <string>

#include "firmware_host/console/console_backend.hpp"
#include "hw/unit_description.hpp"
#include "sched/task_stats.hpp"

namespace procam::console {

// frames, the frame lock's fields, and one error per overrunning task, skipped frames and
// dropped statistics samples.
void addExecutiveFigures(ConsoleStatus& status, const sched::ExecutiveStats& stats);

// Projector and camera names in unit order and each device's backend; `has_controller(j)`: a
// simulated DLPC350 behind the real driver drives projector j.
void addSimulatedDevices(ConsoleStatus& status, const hw::UnitDescription& unit,
                         const std::function<bool(int)>& has_controller);

// "N USB error(s) talking to the projector controllers (M reprogrammed after a power cycle)",
// or "" when there were none.
std::string usbErrorsLine(std::uint64_t usb_errors, std::uint64_t reprograms);

}  // namespace procam::console
