#pragma once
// A slot plan's frame as the DLPC350's video-port pattern sequence: the 24 slots become 24
// one-bit pattern LUT entries, entry k showing bit-plane k of the incoming 24-bit video frame.
//
// Choice (documented in docs/drivers.md): the renderer already packs every plane as it must be
// shown (bit k of the packed frame = slot k, complements packed inverted), so no entry uses the
// controller's invert bit; the controller only picks planes, LEDs and timing. Slot 0 waits for
// VSYNC and swaps the video buffer; slots 1-23 follow on the internal timer. A dark or black slot
// carries no LED (its packed plane is all zero anyway). When the plan's frames disagree on a lit
// slot's LEDs, each frame gets its own 24 entries (up to 5 frames in the 128-entry LUT), the
// sequencer then steps through the cycle one VSYNC at a time from start(); longer cycles that
// disagree are refused.
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "drivers/dlpc350_protocol.hpp"
#include "drivers/projector_controller.hpp"
#include "sched/slot_plan.hpp"

namespace procam::drivers::dlpc350 {

inline constexpr std::size_t kMaxLutEntries = 128;

struct LutConfig {
  std::uint8_t entries_minus_1 = 23;
  std::uint8_t repeat = 1;  // 1: repeat the sequence (each VSYNC restarts it)
  std::uint8_t patterns_per_trig_out2_minus_1 = 23;
  std::uint8_t images_minus_1 = 0;
};

struct TrigOutCodes {
  std::uint8_t invert = 0;
  std::uint8_t rising = kTrigDelayZeroCode;
  std::uint8_t falling = kTrigDelayZeroCode;
};

struct Sequence {
  std::vector<PatternEntry> entries;
  LutConfig lut;
  std::uint32_t exposure_us = 0;
  std::uint32_t period_us = 0;
  TrigOutCodes trig_out1, trig_out2;
};

std::expected<Sequence, std::string> sequenceFromPlan(const sched::SlotPlan& plan, int projector,
                                                      const SequenceTiming& timing);

}  // namespace procam::drivers::dlpc350
