// Calibration files: round trip, the layouts other tools write, and one clear error for each kind
// of bad file (label unit).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core/persistence.hpp>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/calib_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

class CalibIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("procam_calib_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void expectSameRig(const ProCamRig& a, const ProCamRig& b) {
  EXPECT_EQ(cv::norm(a.camera.K - b.camera.K), 0);
  EXPECT_EQ(cv::norm(a.projector.K - b.projector.K), 0);
  EXPECT_EQ(cv::norm(a.camera.dist - b.camera.dist), 0);
  EXPECT_EQ(cv::norm(a.projector.dist - b.projector.dist), 0);
  EXPECT_EQ(cv::norm(a.cam_to_proj.R - b.cam_to_proj.R), 0);
  EXPECT_EQ(cv::norm(a.cam_to_proj.T - b.cam_to_proj.T), 0);
  EXPECT_EQ(a.camera.size, b.camera.size);
  EXPECT_EQ(a.projector.size, b.projector.size);
}

TEST_F(CalibIo, RoundTripIsExactAndReadableByFileStorage) {
  ProCamRig rig = test::syntheticRig();
  rig.camera_rms_px = 0.25;
  rig.projector_rms_px = 0.5;
  rig.joint_rms_px = 0.45;
  const fs::path f = dir_ / "calib.yml";
  ASSERT_TRUE(writeRigCalibration(f, rig));
  auto back = readCalibration(f);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->layout, CalibrationLayout::kProcamRig);
  expectSameRig(back->rig, rig);
  EXPECT_DOUBLE_EQ(back->rig.joint_rms_px, 0.45);
  // The documented keys, straight through OpenCV.
  cv::FileStorage fsr(f.string(), cv::FileStorage::READ);
  cv::Mat K, R, T;
  fsr["camera"]["camera_matrix"] >> K;
  fsr["R"] >> R;
  fsr["T"] >> T;
  EXPECT_EQ(K.at<double>(0, 0), rig.camera.fx());
  EXPECT_EQ(static_cast<int>(fsr["projector"]["image_width"]), rig.projector.size.width);
  EXPECT_EQ(T.at<double>(0), rig.cam_to_proj.T[0]);
  EXPECT_EQ(R.rows, 3);
  // No temporary left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(CalibIo, CameraOnlyFileRoundTrips) {
  const ProCamRig rig = test::syntheticRig();
  const fs::path f = dir_ / "camera.yml";
  ASSERT_TRUE(writeCameraCalibration(f, rig.camera, 0.3));
  auto back = readCalibration(f);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->layout, CalibrationLayout::kOpenCvCamera);
  EXPECT_FALSE(back->has_projector);
  EXPECT_EQ(cv::norm(back->rig.camera.K - rig.camera.K), 0);
  auto rig_read = readRigCalibration(f);
  ASSERT_FALSE(rig_read);
  EXPECT_NE(rig_read.error().find("camera only"), std::string::npos) << rig_read.error();
}

void writeOther(const fs::path& f, const ProCamRig& rig, bool kamino) {
  cv::FileStorage o(f.string(), cv::FileStorage::WRITE);
  const cv::Mat R(rig.cam_to_proj.R), T(rig.cam_to_proj.T);
  if (kamino) {
    o << "img_shape" << (cv::Mat_<double>(2, 1) << rig.camera.size.height, rig.camera.size.width);
    o << "rms" << 0.857;
    o << "cam_int" << cv::Mat(rig.camera.K) << "cam_dist" << rig.camera.distortionMat();
    o << "proj_int" << cv::Mat(rig.projector.K) << "proj_dist" << rig.projector.distortionMat();
    o << "roration" << R << "translation" << T;
  } else {
    o << "Kc" << cv::Mat(rig.camera.K) << "kc" << rig.camera.distortionMat();
    o << "Kp" << cv::Mat(rig.projector.K) << "kp" << rig.projector.distortionMat();
    o << "Rp" << R << "Tp" << T;
    o << "frameWidth" << rig.camera.size.width << "frameHeight" << rig.camera.size.height;
    o << "screenResX" << rig.projector.size.width << "screenResY" << rig.projector.size.height;
    o << "cam_error" << 0.2 << "proj_error" << 0.4 << "stereo_error" << 0.35;
  }
}

TEST_F(CalibIo, ReadsTheLayoutsOtherToolsWrite) {
  const ProCamRig rig = test::syntheticRig();
  for (bool kamino : {true, false}) {
    const fs::path f = dir_ / (kamino ? "calibration_result.xml" : "calibration.xml");
    writeOther(f, rig, kamino);
    auto back = readCalibration(f);
    ASSERT_TRUE(back) << back.error();
    EXPECT_EQ(back->layout,
              kamino ? CalibrationLayout::kProcamCalibrationSample : CalibrationLayout::kKcKp);
    ProCamRig expect = rig;
    if (kamino) expect.projector.size = {};  // that layout does not store it
    expectSameRig(back->rig, expect);
    if (kamino) {
      EXPECT_DOUBLE_EQ(back->rig.joint_rms_px, 0.857);
    } else {
      EXPECT_DOUBLE_EQ(back->rig.projector_rms_px, 0.4);
    }
  }
}

// Writes `body` as a YAML file and expects readCalibration to fail with all of `words`.
void expectRefused(const fs::path& f, const std::string& body,
                   std::initializer_list<const char*> words) {
  std::ofstream(f) << "%YAML:1.0\n---\n" << body;
  auto r = readCalibration(f);
  ASSERT_FALSE(r) << body;
  for (const char* w : words) EXPECT_NE(r.error().find(w), std::string::npos) << r.error();
}

const char* kMat3 = "!!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n";

TEST_F(CalibIo, BadFilesGiveOneClearError) {
  const fs::path f = dir_ / "bad.yml";
  const std::string K =
      std::string(kMat3) + "  data: [ 1000., 0., 640., 0., 1000., 480., 0., 0., 1. ]\n";
  const std::string D =
      "!!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [ 0., 0., 0., 0., 0. ]\n";
  expectRefused(f, "camera_matrix: " + K + "distortion_coefficients: " + D + "image_width: 640\n",
                {"bad.yml", "image_height", "missing"});
  expectRefused(f,
                "camera_matrix: " + std::string(kMat3) +
                    "  data: [ 1000., 0., 640., 0., .nan, 480., 0., 0., 1. ]\n"
                    "distortion_coefficients: " +
                    D + "image_width: 640\nimage_height: 480\n",
                {"camera_matrix", "non-finite"});
  expectRefused(f,
                "camera_matrix: " + std::string(kMat3) +
                    "  data: [ 0., 0., 640., 0., 0., 480., 0., 0., 1. ]\n"
                    "distortion_coefficients: " +
                    D + "image_width: 640\nimage_height: 480\n",
                {"singular"});
  expectRefused(
      f,
      "Kc: " + K + "kc: " + D + "Kp: " + K + "kp: " + D + "Rp: " + std::string(kMat3) +
          "  data: [ 1., 0., 0., 0., 1., 0., 0., 0., 2. ]\nTp: !!opencv-matrix\n  rows: 3\n  "
          "cols: 1\n  dt: d\n  data: [ 1., 2., 3. ]\nframeWidth: 640\nframeHeight: 480\n"
          "screenResX: 800\nscreenResY: 600\n",
      {"Rp", "not a rotation"});
  // dt: u read 1000 as 255 (and i would truncate): only real element types are calibrations.
  for (const char* dt : {"u", "i", "w"})
    expectRefused(f,
                  "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: " + std::string(dt) +
                      "\n  data: [ 1000, 0, 640, 0, 1000, 480, 0, 0, 1 ]\n"
                      "distortion_coefficients: " +
                      D + "image_width: 640\nimage_height: 480\n",
                  {"bad.yml", "camera_matrix", "element type '", "expected 'd' or 'f'"});
  expectRefused(f, "focal: 1000\nwidth: 640\n", {"unknown calibration layout", "focal", "width"});
  expectRefused(
      f,
      "camera_matrix: " + K +
          "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  "
          "cols: 12\n  dt: d\n  data: [ 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0. ]\n"
          "image_width: 640\nimage_height: 480\n",
      {"12 coefficients"});
  expectRefused(f,
                "camera_matrix: " + K + "distortion_coefficients: " + D +
                    "image_width: -4\nimage_height: 480\n",
                {"image_width", "-4"});
  std::ofstream(f) << "this is not yaml: [";
  EXPECT_FALSE(readCalibration(f));
  EXPECT_FALSE(readCalibration(dir_ / "missing.yml"));
}

TEST_F(CalibIo, InvalidRigIsNotWritten) {
  ProCamRig rig = test::syntheticRig();
  rig.cam_to_proj.R(1, 1) = 5;
  const fs::path f = dir_ / "calib.yml";
  auto r = writeRigCalibration(f, rig);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("not written"), std::string::npos) << r.error();
  EXPECT_FALSE(fs::exists(f));
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace procam::vision
