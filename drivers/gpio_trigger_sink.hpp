#pragma once
// The executive's TriggerSink on GPIO: each camera's trigger is one output line of a single bulk
// request. fire() (real-time thread) raises the camera's line at once, so the rising edge, which
// starts the exposure, costs one ioctl after the executive's wake; a helper thread on the same
// clock lowers it `width` later (the falling edge matters only to cameras in level-trigger mode
// and to the minimum pulse width, so it may come a wake-up latency late).
//
// Both threads change the wanted mask of the whole group; one of them at a time (holding a token)
// writes it to the lines and re-reads it after its ioctl, writing again when it moved, so the
// lines always end with the newest mask and GpioOutputs::set() is never called concurrently. If
// fire() finds the lowering thread mid-write, the rising edge goes out with that thread's next
// write, one ioctl later. No locks, no waiting, no allocation on the real-time path.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "drivers/gpio.hpp"
#include "sched/clock.hpp"
#include "sched/spsc_ring.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::drivers {

struct TriggerLine {
  int camera = 0;
  sched::Nanos width{0};  // 0: the options' default width
};

struct GpioTriggerOptions {
  sched::Nanos default_width{20'000};
  // A late (invalid) trigger is still pulsed by default so that the camera's frame sequence keeps
  // one frame per trigger; the frame matcher marks that frame invalid.
  bool pulse_invalid = true;
};

struct GpioTriggerCounters {
  std::uint64_t pulses = 0;
  std::uint64_t skipped_invalid = 0;
  std::uint64_t unknown_camera = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t fall_queue_full = 0;  // pulse cut short: lowered at once
  std::uint64_t log_dropped = 0;      // fired events the matcher side did not take in time
};

class GpioTriggerSink final : public sched::TriggerSink {
 public:
  // lines[i] is bit i of `outputs` (so outputs->size() == lines.size()).
  GpioTriggerSink(sched::Clock& clock, std::unique_ptr<GpioOutputs> outputs,
                  std::vector<TriggerLine> lines, GpioTriggerOptions options = {});
  ~GpioTriggerSink() override;
  GpioTriggerSink(const GpioTriggerSink&) = delete;
  GpioTriggerSink& operator=(const GpioTriggerSink&) = delete;

  void fire(const sched::TriggerEvent& event) override;

  // The events fired so far, oldest first, for the frame matcher (one consumer thread).
  bool nextFired(sched::TriggerEvent* event);
  GpioTriggerCounters counters() const;

 private:
  struct Fall {
    std::uint64_t bits;
    sched::TimePoint at;
  };
  void write();
  void lowerLoop();

  sched::Clock& clock_;
  std::unique_ptr<GpioOutputs> out_;
  GpioTriggerOptions opt_;
  std::array<std::int8_t, 64> bit_of_camera_;
  std::array<sched::Nanos, 64> width_of_bit_;
  std::atomic<std::uint64_t> wanted_{0};
  std::atomic<bool> writing_{false};
  sched::SpscRing<Fall, 256> falls_;
  sched::SpscRing<sched::TriggerEvent, 1024> fired_;
  std::unique_ptr<sched::Signal> wake_;
  std::unique_ptr<sched::Signal> done_;
  std::unique_ptr<sched::Seat> seat_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> pulses_{0}, skipped_{0}, unknown_{0}, write_errors_{0}, full_{0};
  std::thread lowerer_;
};

}  // namespace procam::drivers
