#pragma once
// The slot grid (I1): slot k of frame f starts at epoch + (f - f0) * P + floor(k * P / S), in
// integer nanoseconds, so no rounding error accumulates however many frames pass. The frame lock
// re-anchors the grid (a new f0, epoch and P) to follow the projector; between re-anchorings the
// formula above holds exactly.
#include <cstdint>

#include "sched/time.hpp"

namespace procam::sched {

// The nominal frame period of a rate: 60 Hz gives 16,666,667 ns.
Nanos framePeriodForRate(double frame_rate_hz);

class FrameGrid {
 public:
  FrameGrid() = default;
  FrameGrid(TimePoint epoch, Nanos period, int slots_per_frame);

  TimePoint frameStart(std::int64_t frame) const {
    return epoch_ + Nanos((frame - first_frame_) * period_.count());
  }
  TimePoint slotStart(std::int64_t frame, int slot) const {
    return frameStart(frame) + slotOffset(slot);
  }
  // floor(k * P / S): slots differ by at most 1 ns in length and the last ends on the next frame.
  Nanos slotOffset(int slot) const { return Nanos(slot * period_.count() / slots_); }
  Nanos slotDuration(int slot) const { return slotOffset(slot + 1) - slotOffset(slot); }
  // The frame containing t (floor; frames before f0 are negative).
  std::int64_t frameAt(TimePoint t) const;

  // From `frame` on, frames start at `start` and last `period`.
  void reanchor(std::int64_t frame, TimePoint start, Nanos period);

  Nanos period() const { return period_; }
  int slotsPerFrame() const { return slots_; }
  TimePoint epoch() const { return epoch_; }
  std::int64_t firstFrame() const { return first_frame_; }

 private:
  TimePoint epoch_{};
  std::int64_t first_frame_ = 0;
  Nanos period_{16'666'667};
  int slots_ = 24;
};

}  // namespace procam::sched
