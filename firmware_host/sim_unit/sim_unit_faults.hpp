#pragma once
// The faults a SimUnit can inject, each switched on by its setting (frames are unit frames,
// counted across runs; a window [from, to) with to <= from is off). What each one exercises in
// the daemon code and what UnitStats counts for it: docs/sim_unit.md.
#include <cstdint>

#include "sched/time.hpp"
#include "sched/wake_latency.hpp"

namespace procam::unit {

struct FaultWindow {
  int device = 0;  // camera or projector index
  std::int64_t from = 0, to = 0;
  bool on() const { return to > from; }
  bool covers(std::int64_t frame) const { return on() && frame >= from && frame < to; }
};

struct SimUnitFaults {
  // Every Nth frame of camera `drop_camera` (-1: every camera) is lost in the sensor (0: none).
  int drop_every = 0;
  int drop_camera = -1;
  // The camera stops delivering frames (hung sensor), and works again from `to` on.
  FaultWindow camera_stall;
  // The projector takes no frames (and sends no frame-start edges when the lock follows it): it
  // is off the video link, dark in the office, and back from `to` on.
  FaultWindow projector_gone;
  // The projector's USB controller is unplugged at `from` and plugged back, power-cycled, at
  // `to` (it then has lost its sequence). Needs a simulated DLPC350 on that projector.
  FaultWindow usb_unplug;
  // Every `late_wake_every`-th timed wake of the real-time thread comes `late_wake` late
  // (0: none). Beyond a slot's margin the frame's trigger fires late and its capture is invalid;
  // beyond a frame the executive skips frames.
  std::int64_t late_wake_every = 0;
  sched::Nanos late_wake{0};
};

// The wake-latency model for late_wake_every: exact and reproducible, so tests can count.
class PeriodicLateWake final : public sched::WakeLatency {
 public:
  PeriodicLateWake(std::int64_t every, sched::Nanos late) : every_(every), late_(late) {}
  sched::Nanos next() override {
    ++wakes_;
    if (every_ > 0 && wakes_ % every_ == 0) {
      ++injected_;
      return late_;
    }
    return sched::Nanos(0);
  }
  std::uint64_t injected() const { return injected_; }

 private:
  std::int64_t every_;
  sched::Nanos late_;
  std::int64_t wakes_ = 0;
  std::uint64_t injected_ = 0;
};

}  // namespace procam::unit
