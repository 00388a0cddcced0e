#include "sched/frame_grid.hpp"

#include <cmath>

namespace procam::sched {

Nanos framePeriodForRate(double frame_rate_hz) {
  return Nanos(std::llround(1e9 / frame_rate_hz));
}

FrameGrid::FrameGrid(TimePoint epoch, Nanos period, int slots_per_frame)
    : epoch_(epoch), period_(period), slots_(slots_per_frame) {}

std::int64_t FrameGrid::frameAt(TimePoint t) const {
  const std::int64_t d = (t - epoch_).count();
  const std::int64_t p = period_.count();
  std::int64_t q = d / p;
  if (d % p != 0 && d < 0) --q;  // floor, not truncation, before the epoch
  return first_frame_ + q;
}

void FrameGrid::reanchor(std::int64_t frame, TimePoint start, Nanos period) {
  first_frame_ = frame;
  epoch_ = start;
  period_ = period;
}

}  // namespace procam::sched
