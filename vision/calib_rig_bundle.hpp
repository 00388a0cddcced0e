#pragma once
// The unit's joint refinement: one bundle adjustment (Triggs, McLauchlan, Hartley, Fitzgibbon,
// "Bundle Adjustment - A Modern Synthesis", Vision Algorithms 1999, LNCS 1883, 2000) over every
// device of the unit and every board pose the calibration showed, after the pairwise
// calibration (unit_calibration.hpp) has given a start.
//
// Parameters: every camera's and projector's world -> device pose (camera 0 held: the surveyed
// frame), their intrinsics and five distortion coefficients, and every board pose (board ->
// world). Residuals, each divided by its measurement noise:
//  - the chessboard corners in every camera that found them (coded and lens-only views);
//  - the decoded projector coordinates of every sampled camera pixel on the board, in every
//    camera, for the projector whose codes the view showed: the pixel's ray meets the board
//    plane, the point is projected into the projector (so both cameras' codes tie them to each
//    other through the projector, which stereoCalibrate's corners alone cannot).
// The noise of each class (corners per camera, codes per camera-projector pair) is re-estimated
// from its residuals between rounds (variance components), with outliers beyond a multiple of
// it dropped.
//
// Solver: Ceres Solver's Levenberg-Marquardt with exact Jacobians (automatic differentiation of
// camera_model_autodiff.hpp's lens) and the board poses eliminated by the Schur complement
// (DENSE_SCHUR: each board pose touches only its own view's residuals, a 6x6 block; the reduced
// system over the devices is under 120 parameters for a unit). The poses' uncertainty comes from
// ceres::Covariance at the solution.
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/calib_projector.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

struct BundleDevice {
  std::string name;
  CameraModel model;
  Pose world_to_device;   // X_device = R X_world + T
  bool present = false;   // takes part (calibrated before)
  bool fix_pose = false;  // camera 0: the surveyed frame
};

struct BundleView {
  std::string name;
  int projector = -1;   // whose codes were shown (unit order); -1: white only
  Pose board_to_world;  // the start
  // Per camera (unit order): the board's corners as detected (empty: not found), and the decoded
  // projector coordinates (empty maps: none).
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<DecodedView> codes;
};

struct BundleProblem {
  BoardSpec board;
  std::vector<BundleDevice> cameras, projectors;
  std::vector<BundleView> views;
};

struct BundleOptions {
  // Sample every Nth camera pixel in x and y for the codes. Measured on the same captures
  // (docs/unit_calibration.md): 16 leaves the desk 10.6 mm off, 8 about 1 mm, 4 0.7 mm, at
  // 0.3, 0.9 and 3.0 s CPU for the whole refinement.
  int code_stride = 4;
  double board_margin_squares = 0.5;  // code samples from this far beyond the inner corners
  // Starting noise per residual axis (re-estimated from the residuals when estimate_noise).
  double corner_sigma_px = 0.035;
  double code_sigma_px = 0.2;
  bool estimate_noise = true;
  int rounds = 3;  // solve, re-estimate the noise and drop outliers, solve again
  // Outliers: beyond max(first_gate_px, first_gate_factor * median) in the first round, then
  // beyond outlier_sigmas times the class's noise (2D distance).
  double first_gate_px = 3.0;
  double first_gate_factor = 4.0;
  double outlier_sigmas = 5.0;
  int max_iterations = 30;
  bool refine_camera_intrinsics = true;
  bool refine_projector_intrinsics = true;
  // Distortion coefficients refined (k1 k2 p1 p2 k3, the first N); the rest are held (the
  // projectors' at zero). The projectors' tangential terms trade off against their principal
  // point over their few views: all five left wall_west 2.1-2.4 px and 0.14 deg off, k1 k2
  // 1.4 px and 0.09 deg (unit_calibration_accuracy_test's variants).
  int camera_distortion = 5;
  int projector_distortion = 2;
};

// Per device: the evidence and how well it pins the pose down (1-sigma from the inverse of the
// reduced normal matrix at the solution, with the noise as estimated).
struct BundleDeviceReport {
  std::string name;
  int views = 0;                 // board poses with corners (cameras) or codes (projectors)
  std::size_t corners = 0;       // corner observations (cameras)
  std::size_t codes = 0;         // code samples (cameras: seen by it; projectors: of its codes)
  double rms_px = 0;             // corners (cameras) or codes in projector px (projectors)
  double sigma_position_mm = 0;  // of the device's centre, total
  double sigma_depth_mm = 0;     // of the centre along the device's optical axis
  double sigma_rotation_deg = 0;
  // Cameras: the same from the corners alone (what cv::stereoCalibrate had); NaN for projectors
  // and for camera 0.
  double sigma_position_corners_only_mm = 0;
  double sigma_rotation_corners_only_deg = 0;
};

struct BundleResult {
  std::vector<BundleDevice> cameras, projectors;  // refined
  std::vector<Pose> board_to_world;               // per view
  std::vector<BundleDeviceReport> camera_reports, projector_reports;
  int iterations = 0;                       // LM iterations over all rounds
  double initial_cost = 0, final_cost = 0;  // sum of squared normalised residuals, last round
  std::size_t corners = 0, codes = 0, outliers = 0;
  double corner_rms_px = 0, code_rms_px = 0;  // unweighted, over all kept observations
};

std::expected<BundleResult, std::string> refineUnitBundle(const BundleProblem& problem,
                                                          const BundleOptions& options = {});

}  // namespace procam::vision
