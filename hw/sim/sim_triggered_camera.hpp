#pragma once
// A frame-level simulated camera in external-trigger mode: each rising edge on its trigger input
// (a simulated GPIO line, wired from the host's trigger output) starts an exposure, and the frame
// appears on a simulated V4L2 node stamped with the start of exposure. What the frame shows comes
// from a fill callback (the simulated office supplies one); dropped frames are lost in the sensor
// and show up as sequence gaps.
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <span>

#include "drivers/gpio.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/sim/sim_v4l2_device.hpp"

namespace procam::hw::sim {

struct SimTriggeredCameraConfig {
  unsigned trigger_line = 0;     // input line of the simulated chip
  sched::Nanos latency{10'000};  // trigger edge to start of exposure
  sched::Nanos jitter{0};        // uniform, added to the latency
  int drop_every = 0;            // every Nth frame lost (0: none)
  std::uint64_t seed = 1;
  // What the exposure starting at `start` sees (default: the node's test pattern).
  std::function<void(std::span<std::uint8_t> image, sched::TimePoint start)> scene;
};

class SimTriggeredCamera {
 public:
  static drivers::Result<std::unique_ptr<SimTriggeredCamera>> create(
      SimGpioChip& chip, SimV4l2Device& node, SimTriggeredCameraConfig config);

  // Turns every trigger edge seen so far into a frame (or a loss). Returns frames emitted.
  int service();
  std::uint64_t triggers() const { return triggers_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  SimTriggeredCamera(std::unique_ptr<drivers::GpioEdgeInput> in, SimV4l2Device& node,
                     SimTriggeredCameraConfig config);

  std::unique_ptr<drivers::GpioEdgeInput> in_;
  SimV4l2Device& node_;
  SimTriggeredCameraConfig cfg_;
  std::mt19937_64 rng_;
  std::uint64_t triggers_ = 0, dropped_ = 0;
};

}  // namespace procam::hw::sim
