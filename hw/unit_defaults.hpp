#pragma once
// What a unit description gets when it does not say: the timing limits of each projector
// controller procam knows, and the task table of a unit that lists no tasks.
#include <optional>
#include <string_view>
#include <vector>

#include "sched/unit_timing.hpp"

namespace procam::hw {

// The controller names accepted in unit files.
inline constexpr std::string_view kControllers[] = {"dlpc350", "dlpc900", "generic"};

// The limits of `controller` (FACTS.md), or nullopt for an unknown name. The name field is empty.
std::optional<sched::ProjectorTiming> controllerPreset(std::string_view controller);

// The largest max_planes_per_frame a file may claim for the controller: the DLPCs' 24-bit video
// frame carries 24 planes whatever a file says.
int controllerPlaneLimit(std::string_view controller);

// capture, decode, triangulate, model, render (essential), present (real-time, essential),
// diagnostics: budgets that fit a 60 Hz frame on one worker thread with 20% headroom.
std::vector<sched::TaskSpec> defaultTasks();

}  // namespace procam::hw
