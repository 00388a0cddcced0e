// Change detection (vision/change_detection): a moved board is found, noise at the camera's level
// is ignored, a moved projector is drift rather than change, and the random-texture mode does the
// same from images.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/vision/model_scene.hpp"
#include "vision/change_detection.hpp"

namespace pv = procam::vision;
using procam::test::lookAt;

namespace {

const pv::CameraModel kCam = procam::test::testCamera(320, 240, 300);
const pv::CameraModel kProj = procam::test::testCamera(1024, 768, 900);
const pv::Pose kW2C = lookAt({-300, -300, 0}, {0, 250, 2300});
const pv::Pose kW2P = lookAt({300, -400, 0}, {0, 250, 2300});
constexpr double kCodeNoise = 0.15;  // projector px, one sigma

procam::test::CodeView codes(double board_shift, std::uint64_t seed, const pv::Pose& w2p = kW2P) {
  return procam::test::renderCodes(procam::test::officeScene(true, board_shift), kCam, kW2C, kProj,
                                   w2p, 0, kCodeNoise, seed);
}

// Pixels whose surface really changed (depth moved by more than 1 mm, or validity changed).
cv::Mat truthChanged(const procam::test::CodeView& a, const procam::test::CodeView& b) {
  const auto pa = procam::test::renderPointMap(procam::test::officeScene(true, 0), kCam, kW2C);
  const auto pb = procam::test::renderPointMap(procam::test::officeScene(true, 120), kCam, kW2C);
  cv::Mat t(pa.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const bool va = std::isfinite(a.col.at<float>(y, x)),
                 vb = std::isfinite(b.col.at<float>(y, x));
      const double d =
          std::abs(cv::norm(pa.at<cv::Vec3f>(y, x)) - cv::norm(pb.at<cv::Vec3f>(y, x)));
      if (va != vb || (va && d > 1.0)) t.at<uchar>(y, x) = 255;
    }
  return t;
}

}  // namespace

TEST(ChangeDetection, FindsTheMovedBoard) {
  const auto before = codes(0, 1), after = codes(120, 2);
  auto r =
      pv::detectCodeChange(before.col, before.row, after.col, after.row, {.noise = kCodeNoise});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->kind, pv::ChangeKind::kSurfaceChanged) << pv::changeKindName(r->kind);
  const cv::Mat truth = truthChanged(before, after);
  const double truth_n = cv::countNonZero(truth);
  ASSERT_GT(truth_n, 500);
  cv::Mat hit, false_alarm;
  cv::bitwise_and(truth, r->changed, hit);
  cv::bitwise_and(~truth, r->changed, false_alarm);
  // Pixels with tiny code shifts (depth change under a few mm) can stay below 4 sigma.
  EXPECT_GT(cv::countNonZero(hit) / truth_n, 0.85);
  EXPECT_LT(cv::countNonZero(false_alarm) / truth_n, 0.05);
  EXPECT_EQ(r->pixels.size(), std::size_t(cv::countNonZero(r->changed)));
  for (auto id : r->pixels) ASSERT_EQ(r->changed.at<uchar>(id / 320, id % 320), 255);
}

TEST(ChangeDetection, IgnoresNoiseAtTheCameraLevel) {
  const auto a = codes(0, 3), b = codes(0, 4);
  auto r = pv::detectCodeChange(a.col, a.row, b.col, b.row, {.noise = kCodeNoise});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->kind == pv::ChangeKind::kNone || r->kind == pv::ChangeKind::kNoise)
      << pv::changeKindName(r->kind);
  EXPECT_TRUE(r->pixels.empty());
  EXPECT_LT(double(r->noisy_pixels), 0.001 * double(r->compared));
}

TEST(ChangeDetection, TellsDriftFromChange) {
  // The projector turned by 0.15 degrees on its mount: every code shifts by about 2.4 px.
  const pv::Pose turn =
      pv::Pose::fromRodrigues({0, 0.15 * CV_PI / 180, 0.05 * CV_PI / 180}, {0, 0, 0});
  const auto a = codes(0, 5), drifted = codes(0, 6, kW2P.then(turn));
  auto r = pv::detectCodeChange(a.col, a.row, drifted.col, drifted.row, {.noise = kCodeNoise});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->kind, pv::ChangeKind::kDrift) << pv::changeKindName(r->kind);
  EXPECT_GT(r->drift_magnitude, 1.5);
  EXPECT_LT(double(r->pixels.size()), 0.01 * double(r->compared));
  // Drift and a moved board together: both reported.
  const auto both = codes(120, 7, kW2P.then(turn));
  auto rb = pv::detectCodeChange(a.col, a.row, both.col, both.row, {.noise = kCodeNoise});
  ASSERT_TRUE(rb) << rb.error();
  EXPECT_EQ(rb->kind, pv::ChangeKind::kDriftAndChange) << pv::changeKindName(rb->kind);
  EXPECT_GT(rb->pixels.size(), 500u);
  // And without drift, no drift is reported for a moved board.
  const auto moved = codes(120, 8);
  auto rm = pv::detectCodeChange(a.col, a.row, moved.col, moved.row, {.noise = kCodeNoise});
  ASSERT_TRUE(rm);
  EXPECT_EQ(rm->drift_magnitude, 0.0);
}

TEST(ChangeDetection, DepthMapsAtTheirNoiseLevel) {
  const auto scene0 = procam::test::officeScene(true, 0),
             scene1 = procam::test::officeScene(true, 120);
  const cv::Mat a = procam::test::renderPointMap(scene0, kCam, kW2C, 0.3, 1);
  const cv::Mat b = procam::test::renderPointMap(scene0, kCam, kW2C, 0.3, 2);
  const cv::Mat c = procam::test::renderPointMap(scene1, kCam, kW2C, 0.3, 3);
  auto same = pv::detectDepthChange(a, b, {.noise = 0.3});
  ASSERT_TRUE(same);
  EXPECT_TRUE(same->pixels.empty());
  auto moved = pv::detectDepthChange(a, c, {.noise = 0.3});
  ASSERT_TRUE(moved);
  EXPECT_EQ(moved->kind, pv::ChangeKind::kSurfaceChanged);
  EXPECT_GT(moved->pixels.size(), 500u);
}

TEST(ChangeDetection, RandomTextureMode) {
  const cv::Mat tex = pv::makeRandomTexture(kProj.size, 3, 9);
  auto image = [&](double shift, std::uint64_t seed, const pv::Pose& w2c) {
    return procam::test::renderTextureImage(procam::test::officeScene(true, shift), kCam, w2c,
                                            kProj, kW2P, tex, 0.6, 20, 2.0, seed);
  };
  const cv::Mat ref = image(0, 1, kW2C);
  pv::ChangeOptions o{.noise = 2.0};
  auto noise = pv::detectTextureChange(ref, image(0, 2, kW2C), o);
  ASSERT_TRUE(noise) << noise.error();
  EXPECT_TRUE(noise->pixels.empty()) << pv::changeKindName(noise->kind);
  auto moved = pv::detectTextureChange(ref, image(120, 3, kW2C), o);
  ASSERT_TRUE(moved);
  EXPECT_EQ(moved->kind, pv::ChangeKind::kSurfaceChanged) << pv::changeKindName(moved->kind);
  EXPECT_GT(moved->pixels.size(), 300u);
  // The camera turned a little: the whole image moves, which is drift.
  const pv::Pose turn = pv::Pose::fromRodrigues({0, 0.6 * CV_PI / 180, 0}, {0, 0, 0});
  auto drift = pv::detectTextureChange(ref, image(0, 4, kW2C.then(turn)), o);
  ASSERT_TRUE(drift);
  EXPECT_TRUE(drift->kind == pv::ChangeKind::kDrift ||
              drift->kind == pv::ChangeKind::kDriftAndChange)
      << pv::changeKindName(drift->kind);
  EXPECT_GT(drift->drift_magnitude, 2.0);
}

TEST(ChangeDetection, RefusesBadInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const cv::Mat n(240, 320, CV_32F, nan);
  auto r = pv::detectCodeChange(n, n, n, n);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("NaN-only"), std::string::npos) << r.error();
  EXPECT_FALSE(pv::detectCodeChange(cv::Mat(), cv::Mat(), cv::Mat(), cv::Mat()));
  EXPECT_FALSE(pv::detectCodeChange(n, n, cv::Mat(10, 10, CV_32F), n));
  EXPECT_FALSE(pv::detectDepthChange(cv::Mat(4, 4, CV_32FC3, cv::Scalar::all(nan)),
                                     cv::Mat(4, 4, CV_32FC3, cv::Scalar::all(nan))));
  EXPECT_FALSE(pv::detectTextureChange(cv::Mat(), cv::Mat()));
  EXPECT_FALSE(pv::detectTextureChange(cv::Mat(50, 50, CV_8U, cv::Scalar(7)),
                                       cv::Mat(50, 50, CV_8U, cv::Scalar(7))));
}
