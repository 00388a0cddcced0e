#include "hw/sim/sim_triggered_camera.hpp"

namespace procam::hw::sim {

drivers::Result<std::unique_ptr<SimTriggeredCamera>> SimTriggeredCamera::create(
    SimGpioChip& chip, SimV4l2Device& node, SimTriggeredCameraConfig config) {
  auto in = chip.requestEdges(drivers::EdgeRequest{config.trigger_line, "sim-camera-trigger",
                                                   drivers::EdgeKind::Rising, false});
  if (!in) return std::unexpected(in.error());
  return std::unique_ptr<SimTriggeredCamera>(
      new SimTriggeredCamera(std::move(*in), node, std::move(config)));
}

SimTriggeredCamera::SimTriggeredCamera(std::unique_ptr<drivers::GpioEdgeInput> in,
                                       SimV4l2Device& node, SimTriggeredCameraConfig config)
    : in_(std::move(in)), node_(node), cfg_(std::move(config)), rng_(cfg_.seed) {}

int SimTriggeredCamera::service() {
  int emitted = 0;
  drivers::GpioEdge e;
  while (true) {
    auto got = in_->poll(&e);
    if (!got || !*got) break;
    ++triggers_;
    if (cfg_.drop_every > 0 && triggers_ % static_cast<std::uint64_t>(cfg_.drop_every) == 0) {
      ++dropped_;
      node_.loseFrames(1);
      continue;
    }
    sched::Nanos j(0);
    if (cfg_.jitter.count() > 0)
      j = sched::Nanos(std::uniform_int_distribution<std::int64_t>(0, cfg_.jitter.count())(rng_));
    const sched::TimePoint start = e.timestamp + cfg_.latency + j;
    SimFrame f;
    f.timestamp_ns = sched::toNanos(start);
    if (cfg_.scene) {
      auto scene = cfg_.scene;
      f.fill = [scene, start](std::span<std::uint8_t> image, std::uint32_t) {
        scene(image, start);
      };
    }
    if (node_.emitFrame(f)) ++emitted;
  }
  return emitted;
}

}  // namespace procam::hw::sim
