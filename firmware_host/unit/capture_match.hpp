#pragma once
// A camera frame as the unit hands it on: the frame matcher's verdict turned into a
// MatchedCapture, and the frame lock's state at each frame's triggers (a capture is valid only
// when the lock was locked as its trigger fired). Shared by the simulated and the hardware unit:
// both feed the same V4L2 driver frames through the same matcher.
#include <array>
#include <cstdint>
#include <string_view>

#include "drivers/camera.hpp"
#include "drivers/frame_matcher.hpp"
#include "firmware_host/unit/unit_types.hpp"

namespace procam::unit {

// "" for Matched, else a short static reason ("late trigger", "no trigger", ...).
std::string_view matchOutcomeReason(drivers::MatchOutcome outcome);

// The lock state each executive frame's triggers were placed with, for the last kFrames frames:
// the present task (after the frame's triggers) marks it, the capture task reads it.
class LockMarks {
 public:
  static constexpr std::size_t kFrames = 256;
  void clear() { marks_.fill(Mark{}); }
  void mark(std::int64_t frame, bool locked) {
    marks_[static_cast<std::size_t>(frame) % kFrames] = Mark{frame, locked};
  }
  bool locked(std::int64_t frame) const {
    const Mark& m = marks_[static_cast<std::size_t>(frame) % kFrames];
    return m.frame == frame && m.locked;
  }

 private:
  struct Mark {
    std::int64_t frame = -1;
    bool locked = false;
  };
  std::array<Mark, kFrames> marks_{};
};

// The capture of `frame` (camera `camera`) as matched: `base` turns the executive's frame into
// the unit's. The image is left empty (the caller copies the pixels if it wants them).
MatchedCapture toMatchedCapture(int camera, const drivers::MatchResult& match,
                                const drivers::CapturedFrame& frame, sched::Nanos exposure,
                                std::int64_t base, const LockMarks& marks);

// Counts the capture in the unit's statistics: captures, valid, and why not (unlocked, late,
// unmatched).
void countCapture(const MatchedCapture& capture, const drivers::MatchResult& match,
                  UnitStats& stats);

}  // namespace procam::unit
