#pragma once
// Slot plans and unit timing shared by the DLPC350 tests.
#include "sched/plan_builder.hpp"
#include "sched/slot_plan.hpp"
#include "sched/unit_timing.hpp"

namespace procam::drivers::testing {

inline sched::UnitTiming oneProjectorOneCamera() {
  sched::UnitTiming u;
  u.projectors.push_back(sched::ProjectorTiming{.name = "p0", .controller = "dlpc350"});
  sched::CameraTiming cam;
  cam.name = "c0";
  cam.exposure = sched::Nanos(400'000);
  u.cameras.push_back(cam);
  return u;
}

inline sched::SlotPlan hiddenPlan() {
  sched::PlanRequest r;
  r.kind = sched::PlanKind::Hidden1998;
  r.code_patterns = 4;
  r.display_leds = "g";
  r.pair_slot = 6;
  return sched::buildPlan(r, oneProjectorOneCamera()).value();
}

}  // namespace procam::drivers::testing
