#pragma once
// A camera lens with strong, realistic distortion (five coefficients, or eight with the rational
// terms) for the device-model tests: CameraModel's and its automatic-differentiation twin's.
#include "vision/camera_model.hpp"

namespace procam::vision::test {

inline CameraModel distortedLens(bool rational) {
  CameraModel m;
  m.K = cv::Matx33d(1200, 0, 640.5, 0, 1210, 480.25, 0, 0, 1);
  m.dist = {-0.21, 0.12, 0.001, -0.0007, -0.03, 0, 0, 0};
  if (rational) {
    m.dist[5] = 0.05;
    m.dist[6] = -0.02;
    m.dist[7] = 0.01;
    m.dist_count = 8;
  }
  m.size = {1280, 960};
  return m;
}

}  // namespace procam::vision::test
