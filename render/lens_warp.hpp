#pragma once
// Projector lens distortion, corrected by a final 2D warp. Pass 2 renders an ideal pinhole image
// (the projector's K without distortion, on a canvas enlarged by a margin); the warp gives every
// real projector pixel the ideal image's colour along the ray that pixel actually emits on:
// ideal position = K * undistort(pixel) + margin (vision::CameraModel's OpenCV model, inverted
// exactly by CameraModel::ray).
#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"

namespace procam::render {

struct LensWarp {
  int margin_px = 0;  // ideal canvas = device size + 2 margin on each axis
  bool identity = true;
  // CV_32FC2, device size: ideal-canvas pixel (x, y) to sample for each device pixel. Empty when
  // identity (no distortion): the ideal canvas is the device image itself.
  cv::Mat map;

  static LensWarp make(const vision::CameraModel& projector);
  // An ideal-canvas image (e.g. the blend mask) resampled to device pixels, bilinear.
  cv::Mat toDevice(const cv::Mat& ideal) const;
};

}  // namespace procam::render
