#pragma once
// Projector calibration from structured light, as an inverse camera, and joint refinement.
//
// Method (not Moreno & Taubin's local homographies, which are patented, US 10,008,007):
//  1. The camera is calibrated from the board (calib_camera.hpp); this gives every view's board
//     plane in the camera frame.
//  2. Every decoded camera pixel on the printed board is back-projected: its ray meets the board
//     plane in a 3D board point, which is paired with the pixel's decoded projector coordinate.
//  3. The projector is calibrated from these dense correspondences with cv::calibrateCamera
//     (Zhang's method) and the camera-to-projector pose is averaged from the per-view poses.
//  4. Everything is refined together by Levenberg-Marquardt: camera and projector intrinsics and
//     distortion, every board pose and the camera-to-projector pose, minimising the camera's
//     corner reprojection error and the projector's reprojection error of the dense points
//     (each dense point is re-intersected with its board plane as the parameters move, so no
//     quantity computed from an earlier estimate is held fixed).
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/calib_camera.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

// One board pose as decoded: projector coordinates per camera pixel (CV_32F, NaN invalid), in
// projector pixels (stripe centres), the camera's size.
struct DecodedView {
  std::string name;
  cv::Mat col, row;
};

struct ProjectorCalibrationOptions {
  int sample_stride = 8;              // use every Nth camera pixel in x and y
  double board_margin_squares = 0.5;  // dense points from this far beyond the inner corners
  // Dense points whose projector residual after the first fit exceeds
  // max(outlier_px, outlier_factor * median) are wrong decodes (edges, black squares): dropped.
  double outlier_px = 3.0;
  double outlier_factor = 4.0;
  int min_points_per_view = 200;
  bool joint_refinement = true;
  int max_iterations = 40;
};

struct DenseCorrespondences {
  std::vector<cv::Point2f> camera_px;
  std::vector<cv::Point2f> projector_px;
  std::vector<cv::Point3f> board;  // on the board plane (z = 0), from the camera's pose estimate
};

// Step 2 for one view.
DenseCorrespondences denseCorrespondences(const CameraModel& camera, const Pose& board_to_camera,
                                          const BoardSpec& board, const DecodedView& view,
                                          const ProjectorCalibrationOptions& options = {});

struct ProCamViewReport {
  std::string name;
  std::size_t dense_points = 0;
  double camera_rms_px = 0;           // corners, camera calibrated alone
  double projector_rms_px = 0;        // dense points, projector calibrated alone
  double joint_camera_rms_px = 0;     // corners, after the joint refinement
  double joint_projector_rms_px = 0;  // dense points, after the joint refinement
};

struct ProCamCalibration {
  ProCamRig rig;  // camera_rms_px, projector_rms_px: the separate fits; joint_rms_px: the joint
  double joint_camera_rms_px = 0;     // corners after the joint refinement
  double joint_projector_rms_px = 0;  // dense points after the joint refinement
  int joint_iterations = 0;
  std::vector<ProCamViewReport> views;
};

// `decoded` holds one entry per camera view, in the same order as camera.views; views the camera
// left out are skipped. The projector's size is needed for its initial principal point.
std::expected<ProCamCalibration, std::string> calibrateProCam(
    const BoardSpec& board, const CameraCalibration& camera,
    const std::vector<DecodedView>& decoded, cv::Size projector_size,
    const ProjectorCalibrationOptions& options = {});

}  // namespace procam::vision
