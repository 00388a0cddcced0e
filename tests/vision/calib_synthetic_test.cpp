// Calibration on synthetic rigs with known truth (label unit): board images rendered through the
// camera model with noise, decoded maps traced through the projector model with noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_projector.hpp"

namespace procam::vision {
namespace {

using test::decodeBoard;
using test::renderBoard;
using test::syntheticBoard;
using test::syntheticBoardPoses;
using test::syntheticRig;

std::vector<BoardDetection> detectAll(const ProCamRig& rig, const std::vector<Pose>& poses) {
  std::vector<BoardDetection> det;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const cv::Mat img = renderBoard(rig.camera, syntheticBoard(), poses[i], 2.0, 100 + i);
    det.push_back(detectBoard(syntheticBoard(), img, "view" + std::to_string(i)));
  }
  return det;
}

// The largest focal-length error (%) and principal-point error (px) of a calibrated model.
struct IntrinsicsError {
  double focal_pct, principal_px;
};
IntrinsicsError intrinsicsError(const CameraModel& got, const CameraModel& truth,
                                const char* what) {
  const double efx = 100 * (got.fx() / truth.fx() - 1), efy = 100 * (got.fy() / truth.fy() - 1);
  const double ecx = got.cx() - truth.cx(), ecy = got.cy() - truth.cy();
  std::printf("%s: focal %+.4f / %+.4f %%, principal point %+.3f / %+.3f px\n", what, efx, efy, ecx,
              ecy);
  return {std::max(std::abs(efx), std::abs(efy)), std::max(std::abs(ecx), std::abs(ecy))};
}

// docs/calibration.md's figures for these rigs, each held at 1.5 times (the seeds below fix the
// noise, so every run measures the same, with any number of OpenCV threads): focal length and
// principal point errors of the camera alone 0.031 % and 0.39 px, of the camera after the
// joint refinement 0.007 % and 0.53 px, of the projector 0.0034 % and 0.68 px.
constexpr double kCameraFocalPct = 1.5 * 0.031, kCameraPrincipalPx = 1.5 * 0.39;
constexpr double kJointCameraFocalPct = 1.5 * 0.007, kJointCameraPrincipalPx = 1.5 * 0.53;
constexpr double kProjectorFocalPct = 1.5 * 0.0034, kProjectorPrincipalPx = 1.5 * 0.68;

void expectIntrinsicsNear(const CameraModel& got, const CameraModel& truth, const char* what,
                          double focal_pct, double principal_px) {
  const IntrinsicsError e = intrinsicsError(got, truth, what);
  EXPECT_LE(e.focal_pct, focal_pct) << what;
  EXPECT_LE(e.principal_px, principal_px) << what;
}

class CalibSynthetic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = syntheticRig();
    poses_ = syntheticBoardPoses();
    detections_ = detectAll(rig_, poses_);
  }
  static ProCamRig rig_;
  static std::vector<Pose> poses_;
  static std::vector<BoardDetection> detections_;
};
ProCamRig CalibSynthetic::rig_;
std::vector<Pose> CalibSynthetic::poses_;
std::vector<BoardDetection> CalibSynthetic::detections_;

TEST_F(CalibSynthetic, CameraFromRenderedBoards) {
  for (const auto& d : detections_) ASSERT_TRUE(d.found()) << d.view << ": " << d.failure;
  auto cal = calibrateCamera(syntheticBoard(), detections_, rig_.camera.size);
  ASSERT_TRUE(cal) << cal.error();
  std::printf("camera rms %.4f px fx %.3f (%.3f) fy %.3f cx %.3f (%.3f) cy %.3f (%.3f)\n",
              cal->rms_px, cal->model.fx(), rig_.camera.fx(), cal->model.fy(), cal->model.cx(),
              rig_.camera.cx(), cal->model.cy(), rig_.camera.cy());
  expectIntrinsicsNear(cal->model, rig_.camera, "camera", kCameraFocalPct, kCameraPrincipalPx);
  EXPECT_LT(cal->rms_px, 0.3);
  EXPECT_EQ(cal->usedViews().size(), poses_.size());
  // Board poses recovered: the board centre within a few mm at 1 m (the camera alone). The
  // detector may number the corners from the opposite end, so compare the centre, not the origin.
  const cv::Vec3d centre(4 * 60.0, 3 * 60.0, 0);
  for (std::size_t i = 0; i < poses_.size(); ++i)
    EXPECT_LT(cv::norm(cal->views[i].board_to_device.apply(centre) - poses_[i].apply(centre)), 5.0)
        << i;
}

TEST_F(CalibSynthetic, ProjectorAndJointRefinementRecoverTruth) {
  auto cam = calibrateCamera(syntheticBoard(), detections_, rig_.camera.size);
  ASSERT_TRUE(cam) << cam.error();
  std::vector<DecodedView> decoded;
  for (std::size_t i = 0; i < poses_.size(); ++i)
    decoded.push_back(decodeBoard(rig_, syntheticBoard(), poses_[i], 0.3, 0, 7 + i));
  auto pc = calibrateProCam(syntheticBoard(), *cam, decoded, rig_.projector.size);
  ASSERT_TRUE(pc) << pc.error();
  const ProCamRig& got = pc->rig;
  const double rot = rotationDifferenceDeg(got.cam_to_proj.R, rig_.cam_to_proj.R);
  const double trans = cv::norm(got.cam_to_proj.T - rig_.cam_to_proj.T);
  std::printf("projector fx %.3f (%.3f) fy %.3f (%.3f) cx %.3f (%.3f) cy %.3f (%.3f)\n",
              got.projector.fx(), rig_.projector.fx(), got.projector.fy(), rig_.projector.fy(),
              got.projector.cx(), rig_.projector.cx(), got.projector.cy(), rig_.projector.cy());
  std::printf(
      "pose: %.4f deg, %.4f mm; rms camera %.4f projector %.4f joint %.4f (cam %.4f, proj "
      "%.4f) in %d iterations\n",
      rot, trans, got.camera_rms_px, got.projector_rms_px, got.joint_rms_px,
      pc->joint_camera_rms_px, pc->joint_projector_rms_px, pc->joint_iterations);
  expectIntrinsicsNear(got.camera, rig_.camera, "camera (joint)", kJointCameraFocalPct,
                       kJointCameraPrincipalPx);
  expectIntrinsicsNear(got.projector, rig_.projector, "projector", kProjectorFocalPct,
                       kProjectorPrincipalPx);
  // Published: 0.0064 degree and 0.154 mm.
  EXPECT_LE(rot, 1.5 * 0.0064);
  EXPECT_LE(trans, 1.5 * 0.154);
  // Projector residuals at the injected noise: RMS of a 2D Gaussian of 0.3 px per axis ~ 0.42.
  EXPECT_NEAR(pc->joint_projector_rms_px, 0.3 * std::sqrt(2.0), 0.05);
}

TEST_F(CalibSynthetic, ParallelBoardsAreRefusedAsDegenerate) {
  // Fronto-parallel boards at different distances and offsets: the focal length is unobservable.
  std::vector<BoardDetection> det;
  for (int i = 0; i < 4; ++i) {
    Pose p;
    p.T = cv::Vec3d(-240 + 60 * i, -180 - 30 * i, 1000 + 150 * i);
    const cv::Mat img = renderBoard(rig_.camera, syntheticBoard(), p, 2.0, 50 + i);
    det.push_back(detectBoard(syntheticBoard(), img, "flat" + std::to_string(i)));
    ASSERT_TRUE(det.back().found()) << i;
  }
  auto cal = calibrateCamera(syntheticBoard(), det, rig_.camera.size);
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().find("parallel"), std::string::npos) << cal.error();
}

TEST_F(CalibSynthetic, TooFewDetectionsNameTheViews) {
  std::vector<BoardDetection> det(detections_.begin(), detections_.begin() + 2);
  det.push_back({"blank.png", {}, "no complete chess:9x7:60 board found"});
  auto cal = calibrateCamera(syntheticBoard(), det, rig_.camera.size);
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().find("blank.png"), std::string::npos) << cal.error();
  EXPECT_NE(cal.error().find("2 usable view"), std::string::npos) << cal.error();
}

TEST_F(CalibSynthetic, DecodedMapsOfTheWrongSizeAreRefused) {
  auto cam = calibrateCamera(syntheticBoard(), detections_, rig_.camera.size);
  ASSERT_TRUE(cam) << cam.error();
  std::vector<DecodedView> decoded(poses_.size());
  for (auto& d : decoded) {
    d.name = "small";
    d.col = cv::Mat(100, 100, CV_32F, cv::Scalar(1));
    d.row = d.col.clone();
  }
  auto pc = calibrateProCam(syntheticBoard(), *cam, decoded, rig_.projector.size);
  ASSERT_FALSE(pc);
  EXPECT_NE(pc.error().find("1280x1024"), std::string::npos) << pc.error();
}

}  // namespace
}  // namespace procam::vision
