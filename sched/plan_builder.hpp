#pragma once
// Makes the slot plans a unit needs from a short description. The plans:
//  - display: every slot a display plane;
//  - hidden (the 1998 scheme): each frame one pattern/complement pair (or white/black reference
//    pair) at `pair_slot`, the other slots display; one capture per camera per frame, so a code set
//    takes (patterns + 2 references) frames per projector; projectors take turns, the others dark
//    in the pair's slots so that a camera sees one projector's code;
//  - fast: capture planes (white, black, pattern/complement pairs) in all but
//    `fast_display_slots` slots, a trigger in each, for cameras that can take 1440 frames/s;
//  - calibration: no display; the whole frame (or each group of slots, for cameras faster than the
//    frame rate) shows one reference or code plane, captured once.
// Display slots are given LEDs in turn from `display_leds` ("g": monochrome green, "rgb": colour).
#include <expected>
#include <string>

#include "sched/slot_plan.hpp"
#include "sched/unit_timing.hpp"

namespace procam::sched {

struct PlanRequest {
  PlanKind kind = PlanKind::DisplayOnly;
  int code_patterns = 10;
  bool references = true;
  std::string display_leds = "g";
  int pair_slot = 0;
  int fast_display_slots = 4;
};

std::expected<PlanRequest, std::string> parsePlanKind(const std::string& name, PlanRequest base);
std::expected<SlotPlan, std::string> buildPlan(const PlanRequest& request, const UnitTiming& unit);

}  // namespace procam::sched
