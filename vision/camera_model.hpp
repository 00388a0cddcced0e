#pragma once
// Pinhole device models shared by calibration, triangulation, rendering and the simulator: a
// camera, or a projector treated as an inverse camera, with OpenCV's lens distortion model, and the
// rigid poses between devices. Units: pixels for images, millimetres for space (by convention; the
// code itself is unit-free). Pixel centres are at integer coordinates, as in OpenCV.
#include <array>
#include <expected>
#include <limits>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace procam::vision {

// OpenCV's distortion vector (k1, k2, p1, p2, k3, k4, k5, k6): radial (rational when k4..k6 are
// set) plus tangential. Only this model is supported; files with 12 or 14 coefficients (thin prism,
// tilt) are refused when read rather than silently truncated.
inline constexpr int kMaxDistortion = 8;

struct CameraModel {
  cv::Matx33d K = cv::Matx33d::eye();      // fx 0 cx / 0 fy cy / 0 0 1 (zero skew)
  cv::Vec<double, kMaxDistortion> dist{};  // unused entries are zero
  int dist_count = 5;                      // how many coefficients the file carries: 4, 5 or 8
  cv::Size size;                           // image size in pixels (0x0: unknown)

  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  double cx() const { return K(0, 2); }
  double cy() const { return K(1, 2); }
  bool hasDistortion() const;

  // Normalised undistorted (x/z, y/z) -> normalised distorted, OpenCV's formula.
  cv::Point2d distortNormalized(cv::Point2d p) const;
  // The inverse, solved by Newton's method to machine precision (cv::undistortPoints stops after a
  // fixed number of fixed-point steps, which is not exact enough for the triangulation table).
  cv::Point2d undistortNormalized(cv::Point2d p) const;

  // Point in the device frame -> pixel (with distortion). NaN when the point is not in front.
  cv::Point2d project(const cv::Vec3d& X) const;
  // Pixel -> ray direction (x, y, 1) in the device frame, distortion removed.
  cv::Vec3d ray(cv::Point2d pixel) const;
  // Pixel -> normalised undistorted coordinates (the ray's x and y).
  cv::Point2d pixelToNormalized(cv::Point2d pixel) const;
  cv::Point2d normalizedToPixel(cv::Point2d n) const;

  cv::Mat distortionMat() const;  // 1 x dist_count, CV_64F, for OpenCV calls
  // Sets dist/dist_count from an OpenCV distortion array; refuses other lengths than 4, 5, 8.
  std::expected<void, std::string> setDistortion(const cv::Mat& d);

  // Finite, positive focal lengths, zero skew row, finite distortion. `what` names the device.
  std::expected<void, std::string> validate(std::string_view what) const;
};

// Rigid transform taking points of frame A to frame B: X_b = R X_a + T.
struct Pose {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{0, 0, 0};

  cv::Vec3d apply(const cv::Vec3d& X) const { return R * X + T; }
  Pose inverse() const;
  // This pose followed by `next` (A->B then B->C gives A->C).
  Pose then(const Pose& next) const;
  cv::Vec3d centreInTarget() const { return T; }             // origin of A, seen in B
  cv::Vec3d centreOfTarget() const { return -(R.t() * T); }  // origin of B, seen in A

  static Pose fromRodrigues(const cv::Vec3d& rvec, const cv::Vec3d& tvec);
  cv::Vec3d rodrigues() const;
  // Orthonormal with determinant +1 (within 1e-6) and finite T.
  std::expected<void, std::string> validate(std::string_view what) const;
};

// Rotation angle of R_a^T R_b in degrees and translation distance, for comparing poses.
double rotationDifferenceDeg(const cv::Matx33d& a, const cv::Matx33d& b);

// One camera and one projector and the pose between them: X_proj = cam_to_proj.apply(X_cam).
// RMS values are reprojection errors in pixels, NaN when unknown (e.g. read from a file that has
// none).
struct ProCamRig {
  CameraModel camera;
  CameraModel projector;
  Pose cam_to_proj;
  double camera_rms_px = std::numeric_limits<double>::quiet_NaN();
  double projector_rms_px = std::numeric_limits<double>::quiet_NaN();
  double joint_rms_px = std::numeric_limits<double>::quiet_NaN();

  std::expected<void, std::string> validate() const;
};

}  // namespace procam::vision
