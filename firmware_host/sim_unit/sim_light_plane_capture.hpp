#pragma once
// PlaneCapture straight from the simulated office: each plane fills one whole projector frame
// (the calibration plan's layout) and each camera exposes inside that frame's first slot, on the
// projectors' true clock. No executive, no drivers: the light transport and the sensor model
// only, so tests of calibration and scanning run without the daemon.
#include "firmware_host/unit/plane_capture.hpp"
#include "hw/sim/light_transport.hpp"
#include "sched/time.hpp"

namespace procam::unit {

class SimLightPlaneCapture final : public PlaneCapture {
 public:
  // Frames are taken from `first_frame` on, one per plane, advancing across calls.
  SimLightPlaneCapture(hw::sim::LightTransport& light, std::int64_t first_frame = 1,
                       sched::Nanos exposure = sched::Nanos(500'000),
                       sched::Nanos trigger_offset = sched::Nanos(60'000));

  std::expected<std::vector<std::vector<cv::Mat>>, std::string> capturePlanes(
      int projector, std::span<const cv::Mat> planes) override;
  int cameraCount() const override;
  std::int64_t nextFrame() const { return next_frame_; }

 private:
  hw::sim::LightTransport& light_;
  std::int64_t next_frame_;
  sched::Nanos exposure_, offset_;
};

}  // namespace procam::unit
