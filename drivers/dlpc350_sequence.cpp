#include "drivers/dlpc350_sequence.hpp"

#include <array>

namespace procam::drivers::dlpc350 {
namespace {

bool lit(sched::SlotRole r) {
  return r != sched::SlotRole::Dark && r != sched::SlotRole::Black;
}

std::expected<TrigOutCodes, std::string> codes(const TriggerOutput& t, const char* which) {
  TrigOutCodes c;
  c.invert = t.invert ? 1 : 0;
  auto rising = trigDelayCode(t.rising_delay);
  if (!rising) return std::unexpected(std::string(which) + " rising: " + rising.error());
  auto falling = trigDelayCode(t.falling_delay);
  if (!falling) return std::unexpected(std::string(which) + " falling: " + falling.error());
  c.rising = *rising;
  c.falling = *falling;
  return c;
}

}  // namespace

std::expected<Sequence, std::string> sequenceFromPlan(const sched::SlotPlan& plan, int projector,
                                                      const SequenceTiming& timing) {
  if (plan.frames.empty()) return std::unexpected("slot plan has no frames: expected at least 1");
  if (projector < 0 || projector >= plan.projectors)
    return std::unexpected("projector " + std::to_string(projector) + ": expected 0.." +
                           std::to_string(plan.projectors - 1));
  if (plan.slots_per_frame != 24)
    return std::unexpected("slots_per_frame " + std::to_string(plan.slots_per_frame) +
                           ": the DLPC350 video-port pattern mode shows exactly 24 planes");
  const auto p = static_cast<std::size_t>(projector);
  for (std::size_t f = 0; f < plan.frames.size(); ++f) {
    const auto& slots = plan.frames[f].projectors.at(p);
    if (slots.size() != 24)
      return std::unexpected("frame " + std::to_string(f) + " projector " +
                             std::to_string(projector) + " has " + std::to_string(slots.size()) +
                             " slots: expected 24");
  }
  // LEDs of slot k in frame f; an unlit slot (dark, black) takes whatever LED is convenient.
  auto ledsAt = [&](std::size_t f, int k) -> int {
    const sched::Slot& s = plan.frames[f].projectors[p][static_cast<std::size_t>(k)];
    return lit(s.role) ? s.leds : -1;
  };
  // One 24-entry frame serves the whole cycle when every frame agrees on every lit slot's LEDs.
  std::array<int, 24> common;
  common.fill(-1);
  bool agree = true;
  for (std::size_t f = 0; f < plan.frames.size() && agree; ++f)
    for (int k = 0; k < 24; ++k) {
      const int l = ledsAt(f, k);
      if (l < 0) continue;
      if (common[static_cast<std::size_t>(k)] < 0)
        common[static_cast<std::size_t>(k)] = l;
      else if (common[static_cast<std::size_t>(k)] != l)
        agree = false;
    }
  const std::size_t frames = agree ? 1 : plan.frames.size();
  if (frames * 24 > kMaxLutEntries) {
    for (int k = 0; k < 24; ++k)
      for (std::size_t f = 1; f < plan.frames.size(); ++f) {
        const int a = ledsAt(0, k), b = ledsAt(f, k);
        if (a >= 0 && b >= 0 && a != b)
          return std::unexpected(
              "slot " + std::to_string(k) + ": LEDs '" +
              sched::ledName(static_cast<std::uint8_t>(a)) + "' in frame 0 but '" +
              sched::ledName(static_cast<std::uint8_t>(b)) + "' in frame " + std::to_string(f) +
              ", and the plan's " + std::to_string(plan.frames.size()) + " frames need " +
              std::to_string(plan.frames.size() * 24) + " LUT entries: expected at most " +
              std::to_string(kMaxLutEntries));
      }
  }
  Sequence seq;
  for (std::size_t f = 0; f < frames; ++f) {
    for (int k = 0; k < 24; ++k) {
      const int l = agree ? common[static_cast<std::size_t>(k)] : ledsAt(f, k);
      PatternEntry e;
      e.trigger = k == 0 ? EntryTrigger::InternalOrVsync : EntryTrigger::Continue;
      e.pattern = static_cast<std::uint8_t>(k);
      e.bit_depth = 1;
      e.leds = static_cast<std::uint8_t>(l < 0 ? 0 : l);
      e.buffer_swap = k == 0;  // a new video frame's planes start here
      seq.entries.push_back(e);
    }
  }
  seq.lut.entries_minus_1 = static_cast<std::uint8_t>(seq.entries.size() - 1);
  // Whole microseconds, rounded down: 24 periods must fit in the frame before the next VSYNC.
  const std::int64_t slot_ns = timing.frame_period.count() / 24;
  seq.period_us = static_cast<std::uint32_t>(slot_ns / 1000);
  seq.exposure_us = timing.plane_exposure.count() == 0
                        ? seq.period_us
                        : static_cast<std::uint32_t>(timing.plane_exposure.count() / 1000);
  auto t1 = codes(timing.trig_out1, "TRIG_OUT_1");
  if (!t1) return std::unexpected(t1.error());
  auto t2 = codes(timing.trig_out2, "TRIG_OUT_2");
  if (!t2) return std::unexpected(t2.error());
  seq.trig_out1 = *t1;
  seq.trig_out2 = *t2;
  return seq;
}

}  // namespace procam::drivers::dlpc350
