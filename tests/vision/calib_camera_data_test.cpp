// Camera calibration on the shared sample (label data): the chessboard in each pose's white frame.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_paths.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_io.hpp"

namespace procam::vision {
namespace {

TEST(CalibCameraData, SampleChessboardMatchesShippedCalibration) {
  const auto shared = test::sharedDir();
  PROCAM_SKIP_WITHOUT(shared, "no ../shared datasets");
  const auto root = *shared / "datasets/procam-calibration-sample";
  // Only an absent sample skips: a sample missing an image fails below.
  PROCAM_SKIP_WITHOUT(std::filesystem::exists(root), "no " << root.string());
  auto board = parseBoardSpec("chess:9x7:75");
  ASSERT_TRUE(board) << board.error();
  std::vector<BoardDetection> det;
  cv::Size size;
  for (int i = 0; i < 5; ++i) {
    const auto file = root / ("capture_" + std::to_string(i)) / "graycode_40.png";
    const cv::Mat img = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << file;
    size = img.size();
    det.push_back(detectBoard(*board, img, file.parent_path().filename().string()));
    EXPECT_TRUE(det.back().found()) << det.back().view << ": " << det.back().failure;
  }
  auto cal = calibrateCamera(*board, det, size);
  ASSERT_TRUE(cal) << cal.error();
  auto shipped = readRigCalibration(root / "calibration_result.xml");
  ASSERT_TRUE(shipped) << shipped.error();
  const CameraModel& ref = shipped->camera;
  std::printf(
      "camera rms %.4f px; fx %.2f (shipped %.2f, %+.2f%%) fy %.2f (%.2f, %+.2f%%) cx %.2f "
      "(%.2f) cy %.2f (%.2f)\n",
      cal->rms_px, cal->model.fx(), ref.fx(), 100 * (cal->model.fx() / ref.fx() - 1),
      cal->model.fy(), ref.fy(), 100 * (cal->model.fy() / ref.fy() - 1), cal->model.cx(), ref.cx(),
      cal->model.cy(), ref.cy());
  for (const auto& v : cal->views)
    std::printf("  %s: %s rms %.4f %s\n", v.name.c_str(), v.used ? "used" : "left out", v.rms_px,
                v.reason.c_str());
  // docs/calibration.md publishes a camera RMS of 0.299 px and focal lengths within 0.3% of the
  // shipped file; issue 21 holds a published error at most 1.5 times over.
  constexpr double kMargin = 1.5;
  EXPECT_LE(cal->rms_px, kMargin * 0.299);
  EXPECT_NEAR(cal->model.fx(), ref.fx(), kMargin * 0.003 * ref.fx());
  EXPECT_NEAR(cal->model.fy(), ref.fy(), kMargin * 0.003 * ref.fy());
  EXPECT_EQ(cal->usedViews().size(), 5u);
}

}  // namespace
}  // namespace procam::vision
