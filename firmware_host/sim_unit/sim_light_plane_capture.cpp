#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"

#include <array>

#include "hw/sim/projector_frames.hpp"

namespace procam::unit {

SimLightPlaneCapture::SimLightPlaneCapture(hw::sim::LightTransport& light, std::int64_t first_frame,
                                           sched::Nanos exposure, sched::Nanos trigger_offset)
    : light_(light), next_frame_(first_frame), exposure_(exposure), offset_(trigger_offset) {}

int SimLightPlaneCapture::cameraCount() const {
  return light_.world().cameraCount();
}

std::expected<std::vector<std::vector<cv::Mat>>, std::string> SimLightPlaneCapture::capturePlanes(
    int projector, std::span<const cv::Mat> planes) {
  auto& world = light_.world();
  if (projector < 0 || projector >= world.projectorCount())
    return std::unexpected("projector " + std::to_string(projector) + " is not in the office");
  const cv::Size size = world.projector(projector).model.size;
  const cv::Mat dark = cv::Mat::zeros(size, CV_32SC1);
  std::vector<std::vector<cv::Mat>> out;
  out.reserve(planes.size());
  for (const cv::Mat& plane : planes) {
    if (plane.size() != size || plane.type() != CV_8UC1)
      return std::unexpected("plane for projector " + world.projector(projector).name +
                             ": expected CV_8UC1 of its size");
    // The whole frame shows the plane: every slot carries it, as in the calibration plan.
    std::vector<cv::Mat> slots(static_cast<std::size_t>(world.clock().slotsPerFrame()), plane);
    auto packed = hw::sim::packPlanes(slots);
    if (!packed) return std::unexpected(packed.error());
    const std::int64_t frame = next_frame_++;
    for (int j = 0; j < world.projectorCount(); ++j) {
      auto shown = light_.show(j, frame, j == projector ? *packed : dark);
      if (!shown) return std::unexpected(shown.error());
    }
    std::vector<cv::Mat> per_camera;
    for (int c = 0; c < world.cameraCount(); ++c) {
      const hw::sim::Exposure e{c, world.clock().slotStart(frame, 0) + offset_, exposure_};
      auto img = light_.capture(e);
      if (!img) return std::unexpected(img.error());
      per_camera.push_back(std::move(*img));
    }
    out.push_back(std::move(per_camera));
  }
  return out;
}

}  // namespace procam::unit
