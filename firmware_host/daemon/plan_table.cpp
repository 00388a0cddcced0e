#include "firmware_host/daemon/plan_table.hpp"

#include <algorithm>
#include <cstdio>

#include "firmware_host/daemon/numbers_text.hpp"
#include "sched/frame_grid.hpp"

namespace procam::host {
namespace {

std::string padded(std::string s, std::size_t width) {
  if (s.size() < width) s.resize(width, ' ');
  return s;
}

// Rows end where their last code ends.
void endRow(std::string& out) {
  while (!out.empty() && out.back() == ' ') out.pop_back();
  out += '\n';
}

// A plan is colour when its display slots do not all use the same LEDs.
bool usesColour(const sched::SlotPlan& plan) {
  int leds = -1;
  for (const auto& f : plan.frames)
    for (const auto& proj : f.projectors)
      for (const auto& s : proj)
        if (s.role == sched::SlotRole::Display) {
          if (leds >= 0 && leds != s.leds) return true;
          leds = s.leds;
        }
  return false;
}

// The cameras triggered in slot k of a frame, by number ("01"), "*" when they do not fit.
std::string triggerCode(const sched::FramePlan& frame, int slot, std::size_t width) {
  std::string cams;
  for (const auto& t : frame.triggers)
    if (t.slot == slot) cams += std::to_string(t.camera);
  if (cams.empty()) return ".";
  return cams.size() < width ? cams : "*";
}

std::string projectorName(const sched::UnitTiming& unit, std::size_t p) {
  if (p < unit.projectors.size() && !unit.projectors[p].name.empty())
    return unit.projectors[p].name;
  return "projector" + std::to_string(p);
}

std::string cameraName(const sched::UnitTiming& unit, std::size_t c) {
  if (c < unit.cameras.size() && !unit.cameras[c].name.empty()) return unit.cameras[c].name;
  return "camera" + std::to_string(c);
}

}  // namespace

std::string slotCode(const sched::Slot& slot, bool colour) {
  using sched::SlotRole;
  switch (slot.role) {
    case SlotRole::Display: {
      if (!colour) return "D";
      const std::uint8_t all = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;
      return slot.leds == all ? "Dw" : "D" + sched::ledName(slot.leds);
    }
    case SlotRole::Pattern:
      return "P" + std::to_string(slot.index);
    case SlotRole::Complement:
      return "C" + std::to_string(slot.index);
    case SlotRole::White:
      return "W";
    case SlotRole::Black:
      return "B";
    case SlotRole::Dark:
      return "-";
  }
  return "?";
}

std::string formatPlanTable(const sched::SlotPlan& plan, const sched::UnitTiming& unit) {
  const bool colour = usesColour(plan);
  std::size_t cell = std::to_string(std::max(plan.slots_per_frame - 1, 0)).size() + 1;
  for (const auto& f : plan.frames)
    for (const auto& proj : f.projectors)
      for (const auto& s : proj) cell = std::max(cell, slotCode(s, colour).size() + 1);
  std::size_t label = std::string("trigger").size() + 2;
  for (std::size_t p = 0; p < static_cast<std::size_t>(plan.projectors); ++p)
    label = std::max(label, projectorName(unit, p).size() + 2);

  const sched::FrameGrid grid(sched::TimePoint{}, sched::framePeriodForRate(unit.frame_rate_hz),
                              std::max(plan.slots_per_frame, 1));
  std::string out = "plan '" + std::string(sched::planKindName(plan.kind)) +
                    "': " + std::to_string(plan.frames.size()) + " frames a cycle, " +
                    std::to_string(plan.slots_per_frame) + " slots a frame (" +
                    formatNumbers("%.3f", sched::toMicros(grid.slotDuration(0))) + " us), " +
                    std::to_string(plan.projectors) + " projector(s), " +
                    std::to_string(plan.cameras) + " camera(s), " +
                    std::to_string(plan.code_patterns) + " code patterns\n";
  out += padded("frame", 7) + padded("", label);
  for (int k = 0; k < plan.slots_per_frame; ++k) out += padded(std::to_string(k), cell);
  endRow(out);
  for (std::size_t f = 0; f < plan.frames.size(); ++f) {
    const auto& frame = plan.frames[f];
    for (std::size_t p = 0; p < frame.projectors.size(); ++p) {
      out += padded(p == 0 ? std::to_string(f) : "", 7) + padded(projectorName(unit, p), label);
      for (const auto& s : frame.projectors[p]) out += padded(slotCode(s, colour), cell);
      endRow(out);
    }
    if (plan.cameras > 0) {
      out += padded("", 7) + padded("trigger", label);
      for (int k = 0; k < plan.slots_per_frame; ++k)
        out += padded(triggerCode(frame, k, cell), cell);
      endRow(out);
    }
  }
  out += "legend: D display plane";
  if (colour) out += " (Dr, Dg, Db, Dw: its LEDs red, green, blue, all)";
  out += ", Pn code pattern n, Cn its complement, W white, B black, - dark";
  if (plan.cameras > 0) {
    out += "; trigger: cameras fired in the slot (. none, * several)\ncameras:";
    for (std::size_t c = 0; c < static_cast<std::size_t>(plan.cameras); ++c)
      out += " " + std::to_string(c) + " " + cameraName(unit, c);
  }
  out += "\n";
  return out;
}

std::string formatPlanSummary(const sched::SlotPlan& plan, const sched::UnitTiming& unit) {
  const sched::PlanSummary s = sched::summarize(plan, unit.frame_rate_hz);
  std::string out = "summary: display light " +
                    formatNumbers("%.1f", s.display_light_fraction * 100) + "%, pattern slots " +
                    formatNumbers("%.1f", s.pattern_slots_per_second) + "/s, captures/s";
  if (s.captures_per_second.empty()) out += " none";
  for (std::size_t c = 0; c < s.captures_per_second.size(); ++c)
    out += " " + cameraName(unit, c) + " " + formatNumbers("%.1f", s.captures_per_second[c]);
  out += ", code sets/s " + formatNumbers("%.2f", s.code_sets_per_second) + " per projector\n";
  return out;
}

std::string formatViolations(const std::vector<sched::Violation>& violations) {
  if (violations.empty()) return "plan valid: no violation of I1-I7\n";
  std::string out = std::to_string(violations.size()) + " violation(s):\n";
  for (const auto& v : violations) out += "  " + v.describe() + "\n";
  return out;
}

}  // namespace procam::host
