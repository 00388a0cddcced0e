#include "sched/slot_plan.hpp"

namespace procam::sched {

std::string_view roleName(SlotRole role) {
  switch (role) {
    case SlotRole::Display:
      return "display";
    case SlotRole::Pattern:
      return "pattern";
    case SlotRole::Complement:
      return "complement";
    case SlotRole::White:
      return "white";
    case SlotRole::Black:
      return "black";
    case SlotRole::Dark:
      return "dark";
  }
  return "?";
}

bool isCaptureRole(SlotRole role) {
  return role == SlotRole::Pattern || role == SlotRole::Complement || role == SlotRole::White ||
         role == SlotRole::Black;
}

std::string ledName(std::uint8_t leds) {
  std::string s;
  if (leds & kLedRed) s += 'r';
  if (leds & kLedGreen) s += 'g';
  if (leds & kLedBlue) s += 'b';
  return s.empty() ? "-" : s;
}

std::string_view planKindName(PlanKind kind) {
  switch (kind) {
    case PlanKind::DisplayOnly:
      return "display";
    case PlanKind::Hidden1998:
      return "hidden";
    case PlanKind::FastScan:
      return "fast";
    case PlanKind::Calibration:
      return "calibration";
  }
  return "?";
}

PlanSummary summarize(const SlotPlan& plan, double frame_rate_hz) {
  PlanSummary s;
  s.captures_per_second.assign(static_cast<std::size_t>(plan.cameras), 0.0);
  if (plan.frames.empty()) return s;
  const double frames = static_cast<double>(plan.frames.size());
  long display = 0, patterns = 0, all = 0;
  for (const auto& f : plan.frames) {
    for (const auto& proj : f.projectors) {
      for (const auto& slot : proj) {
        ++all;
        if (slot.role == SlotRole::Display) ++display;
        if (slot.role == SlotRole::Pattern || slot.role == SlotRole::Complement) ++patterns;
      }
    }
    for (const auto& t : f.triggers)
      if (t.camera >= 0 && t.camera < plan.cameras)
        s.captures_per_second[static_cast<std::size_t>(t.camera)] += frame_rate_hz / frames;
  }
  s.display_light_fraction = all ? static_cast<double>(display) / static_cast<double>(all) : 0;
  s.pattern_slots_per_second = static_cast<double>(patterns) / frames * frame_rate_hz;
  // Each scanning plan's cycle captures one complete code set per projector.
  if (plan.kind != PlanKind::DisplayOnly && plan.code_patterns > 0)
    s.code_sets_per_second = frame_rate_hz / frames;
  return s;
}

}  // namespace procam::sched
