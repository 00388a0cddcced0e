#pragma once
// Camera calibration from board detections (Zhang's method through cv::calibrateCamera), with
// per-view reprojection RMS, named rejection of views that failed detection or are outliers, and a
// check for degenerate pose sets (boards all parallel leave the focal length unobservable).
#include <expected>
#include <string>
#include <vector>

#include "vision/calib_board.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

struct CameraCalibrationOptions {
  int min_views = 3;
  // A view whose RMS exceeds max(outlier_factor * median view RMS, outlier_floor_px) is left out
  // and the calibration repeated without it.
  double outlier_factor = 3.0;
  double outlier_floor_px = 1.0;
  // Boards whose normals all lie within this angle of each other are a degenerate set.
  double min_tilt_spread_deg = 5.0;
  int flags = 0;  // extra cv::calibrateCamera flags (e.g. cv::CALIB_FIX_K3)
};

struct CalibrationView {
  std::string name;
  bool used = false;
  std::string reason;                // why it was left out
  double rms_px = 0;                 // reprojection RMS of this view (when used)
  Pose board_to_device;              // X_dev = R X_board + T (when used)
  std::vector<cv::Point2f> corners;  // the detection (when found)
};

struct CameraCalibration {
  CameraModel model;
  double rms_px = 0;  // over all used corners
  std::vector<CalibrationView> views;
  // Indices into `views` of the views used, in order.
  std::vector<int> usedViews() const;
};

std::expected<CameraCalibration, std::string> calibrateCamera(
    const BoardSpec& board, const std::vector<BoardDetection>& detections, cv::Size image_size,
    const CameraCalibrationOptions& options = {});

// Reprojection RMS of one set of model points through a device and a board pose.
double reprojectionRms(const CameraModel& model, const Pose& board_to_device,
                       const std::vector<cv::Point3f>& object,
                       const std::vector<cv::Point2f>& image);

// Largest angle between the normals of any two board poses, in degrees.
double maxNormalSpreadDeg(const std::vector<Pose>& board_poses);

}  // namespace procam::vision
