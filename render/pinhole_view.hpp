#pragma once
// A view as the GPU draws it: an undistorted pinhole (fx, fy, cx, cy) on a canvas of pixels, the
// world-to-device pose, and the depth range. Used for the viewer's eye (pass 1), each projector's
// ideal image (pass 2, before the lens warp) and the blend footprints.
//
// Conventions (one for all passes, so no pass flips anything):
//  - device frame as in OpenCV and vision::CameraModel: x right, y down, z forward;
//  - pixel centres at integer coordinates, pixel (u, v) covers [u-0.5, u+0.5] x [v-0.5, v+0.5];
//  - image row v is framebuffer row v, so glReadPixels returns rows top first, exactly like
//    cv::Mat, and textures uploaded from cv::Mat sample row v at t = (v + 0.5) / height. (GL's
//    window y then points down the image; triangle winding is mirrored, and nothing culls faces.)
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"

namespace procam::render {

struct PinholeView {
  glm::dmat4 world_to_device{1.0};  // X_device = R X_world + T as a 4x4
  double fx = 1, fy = 1, cx = 0, cy = 0;
  int width = 0, height = 0;
  double near_z = 1, far_z = 10000;  // in world units along the device's z axis

  // World point -> clip coordinates, with the conventions above.
  glm::dmat4 clipFromWorld() const;
  glm::dmat4 clipFromDevice() const;
  // Device-frame point -> pixel (no distortion); NaN when behind the device.
  glm::dvec2 pixelOf(const glm::dvec3& world) const;
  glm::dvec3 deviceOf(const glm::dvec3& world) const;
  glm::dvec3 centreInWorld() const;
  cv::Size size() const { return {width, height}; }
};

glm::dmat4 toMat4(const vision::Pose& world_to_device);

// The ideal (distortion-free) view of a device: its K, its pose, its own image size enlarged by
// `margin_px` on every side (the lens warp needs image beyond the edges when the lens bends it in).
PinholeView pinholeFromModel(const vision::CameraModel& model, const vision::Pose& world_to_device,
                             int margin_px = 0);

// A viewer's eye: a pinhole at `eye` looking at `target`, image y along the projection of `down`,
// square pixels with the given horizontal field of view.
PinholeView lookAtView(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& down,
                       cv::Size size, double horizontal_fov_deg);
// The same as a vision model and pose (for code that wants vision types).
vision::Pose poseOf(const PinholeView& view);

// Near and far planes that enclose the points (with 2% slack), so depth precision is spent on the
// scene (pass a bounding box's corners); near is kept at least far/10000 and above zero.
void fitDepthRange(PinholeView& view, const std::vector<glm::dvec3>& world_points);

}  // namespace procam::render
