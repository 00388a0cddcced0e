#include "firmware_host/tracker/tracker_stereo.hpp"

#include <cmath>

namespace procam::unit {

std::array<cv::Vec3d, 2> eyesFromHead(const cv::Vec3d& head_mm, double ipd_mm, double yaw_rad) {
  const cv::Vec3d right(std::sin(yaw_rad), -std::cos(yaw_rad), 0.0);
  const cv::Vec3d half = right * (0.5 * ipd_mm);
  return {head_mm - half, head_mm + half};
}

}  // namespace procam::unit
