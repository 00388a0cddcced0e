#pragma once
// What every binary slot of every frame shows, for every projector of a unit, and when each camera
// is triggered. A plan is a cycle of frames that repeats (a code set spread over frames, say).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sched/time.hpp"

namespace procam::sched {

enum class SlotRole : std::uint8_t { Display, Pattern, Complement, White, Black, Dark };

std::string_view roleName(SlotRole role);
// True for the roles a camera may capture (the structured-light and reference planes).
bool isCaptureRole(SlotRole role);

// LED bits as the DLPC350 numbers them (bit 0 red, 1 green, 2 blue).
inline constexpr std::uint8_t kLedRed = 1;
inline constexpr std::uint8_t kLedGreen = 2;
inline constexpr std::uint8_t kLedBlue = 4;
std::string ledName(std::uint8_t leds);

struct Slot {
  SlotRole role = SlotRole::Dark;
  std::uint8_t leds = 0;  // LEDs lit for this plane (display and capture roles)
  // Display: which display plane of that LED's planes (0-based). Pattern/complement: which code
  // pattern of the plan's code set. Unused (-1) otherwise.
  std::int16_t index = -1;

  friend bool operator==(const Slot&, const Slot&) = default;
};

// A camera exposure inside one slot, capturing the light of one projector.
struct CaptureTrigger {
  int slot = 0;
  int camera = 0;
  int projector = 0;
  Nanos offset{0};    // from the slot start to the trigger edge
  Nanos exposure{0};  // the camera's exposure once triggered
};

struct FramePlan {
  std::vector<std::vector<Slot>> projectors;  // [projector][slot]
  std::vector<CaptureTrigger> triggers;       // sorted by slot, then camera
};

enum class PlanKind : std::uint8_t { DisplayOnly, Hidden1998, FastScan, Calibration };
std::string_view planKindName(PlanKind kind);

struct SlotPlan {
  PlanKind kind = PlanKind::DisplayOnly;
  int slots_per_frame = 24;
  int projectors = 1;
  int cameras = 0;
  int code_patterns = 0;          // patterns in one code set (e.g. 10 column bits: 10)
  bool imperceptible = false;     // I3 applies: every pattern beside its complement in its frame
  std::vector<FramePlan> frames;  // the cycle

  const FramePlan& frame(std::int64_t f) const {
    return frames[static_cast<std::size_t>(f % static_cast<std::int64_t>(frames.size()))];
  }
};

// Figures a person checks first when reading a plan (`procam plan` prints them).
struct PlanSummary {
  double display_light_fraction = 0;        // display slots / all slots, averaged over projectors
  double pattern_slots_per_second = 0;      // pattern and complement slots, all projectors
  std::vector<double> captures_per_second;  // per camera
  double code_sets_per_second = 0;          // complete code sets captured per projector per second
};

PlanSummary summarize(const SlotPlan& plan, double frame_rate_hz);

}  // namespace procam::sched
