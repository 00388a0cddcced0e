#pragma once
// The one thing calibration and board-free scanning ask of the unit's devices: show these binary
// planes on this projector, one at a time with every other projector dark, and give back what
// each camera saw while each plane alone was lit. procamd answers it through the executive and
// the real driver code (triggers over GPIO, frames over V4L2); SimLightPlaneCapture answers it
// straight from the simulated office's light transport, for tests of what sits above.
#include <expected>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::unit {

class PlaneCapture {
 public:
  virtual ~PlaneCapture() = default;
  // planes: CV_8UC1 of the projector's size, non-zero = lit. Returns [plane][camera] images as
  // the cameras read them out (CV_8UC1 or CV_16UC1).
  virtual std::expected<std::vector<std::vector<cv::Mat>>, std::string> capturePlanes(
      int projector, std::span<const cv::Mat> planes) = 0;
  virtual int cameraCount() const = 0;
};

}  // namespace procam::unit
