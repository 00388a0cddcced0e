#pragma once
// Joint Levenberg-Marquardt refinement of a camera-projector rig over all board views (step 4 of
// calib_projector.hpp). Parameters: camera and projector intrinsics with five distortion
// coefficients each, the camera-to-projector pose, one board-to-camera pose per view. Residuals:
// the camera's chessboard corners, and the projector's dense points, each re-intersected with its
// board plane from its camera pixel under the current parameters. Solved with Ceres Solver
// (Levenberg-Marquardt, exact Jacobians by automatic differentiation, the board poses
// eliminated by the Schur complement: each moves only its own view's residuals).
#include <expected>
#include <string>
#include <vector>

#include "vision/calib_projector.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

struct JointProblem {
  CameraModel camera, projector;
  Pose cam_to_proj;
  std::vector<Pose> board_to_camera;              // per view
  std::vector<cv::Point3f> corner_model;          // board model points
  std::vector<std::vector<cv::Point2f>> corners;  // per view, detected in the camera
  std::vector<DenseCorrespondences> dense;        // per view
  // Weights: a camera corner residual counts camera_weight, a dense one projector_weight.
  double camera_weight = 1, projector_weight = 1;
};

struct JointSolution {
  JointProblem refined;
  std::vector<double> camera_rms_px, projector_rms_px;  // per view, unweighted
  double camera_rms_px_all = 0, projector_rms_px_all = 0, rms_px_all = 0;
  int iterations = 0;
};

std::expected<JointSolution, std::string> refineJointly(const JointProblem& problem,
                                                        int max_iterations);

}  // namespace procam::vision
