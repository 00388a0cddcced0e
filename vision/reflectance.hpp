#pragma once
// Reflectance of the display surface, as the 1998 system measured it from the black and white
// reference frames (which also set the decoder's per-pixel thresholds), here in linear light:
//   reflectance  = g(white) - g(black)           (g: the camera's inverse response)
// is albedo times what the projector delivers to that point; dividing out the projector's
// inverse-square fall-off and the incidence cosine gives an albedo map per camera view, which is
// attached to model points (vertices) by projecting them into the camera.
#include <expected>
#include <string>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/camera_response.hpp"
#include "vision/mesh.hpp"

namespace procam::vision {

// black, white: captures of the black and white planes (8/16-bit or float, one size). Pixels
// whose linear difference is under min_contrast (0..1 of full scale) are in shadow: NaN.
// Result: CV_32F linear white - black.
std::expected<cv::Mat, std::string> reflectanceFromFrames(const cv::Mat& black,
                                                          const cv::Mat& white,
                                                          const CameraResponse& response,
                                                          double min_contrast = 0.02);

struct AlbedoOptions {
  // The albedo is relative: scaled so that this percentile of the valid pixels is 1 (the
  // brightest surfaces, usually white walls). Ignored when white_reference > 0.
  double normalise_percentile = 0.95;
  // When > 0: the value of (reflectance x d^2 / cos) measured on a known white target.
  double white_reference = 0;
  double min_cos = 0.1;  // grazing incidence is too uncertain: NaN
};

// reflectance: from reflectanceFromFrames; points, normals: CV_32FC3 maps of the same camera
// (camera frame); projector_centre: the projector's centre in the camera frame (mm).
std::expected<cv::Mat, std::string> albedoMap(const cv::Mat& reflectance, const cv::Mat& points,
                                              const cv::Mat& normals,
                                              const cv::Vec3d& projector_centre,
                                              const AlbedoOptions& options = {});

// Per-vertex reflectance from an albedo map: each point (model frame) is moved into the camera
// (model_to_camera), projected, and takes the bilinear albedo there. With `points` (the camera's
// point map) a vertex is only coloured where the camera saw it (range within visibility_mm), so
// occluded vertices are not painted with what is in front of them. Unseen: NaN.
void attachReflectance(const std::vector<cv::Vec3f>& vertices, const cv::Mat& albedo,
                       const CameraModel& camera, const Pose& model_to_camera,
                       std::vector<float>& reflectance, const cv::Mat& points = {},
                       double visibility_mm = 10.0);

}  // namespace procam::vision
