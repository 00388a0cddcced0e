// Reflectance (vision/camera_response, reflectance): the camera response from a projected ramp,
// the albedo map from black and white frames, and reflectance on model points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/vision/model_scene.hpp"
#include "vision/camera_response.hpp"
#include "vision/local_plane.hpp"
#include "vision/reflectance.hpp"

namespace pv = procam::vision;

namespace {

// A camera with a gamma-like response and a known scene: per pixel gain a and ambient b.
double response(double E, double full) {
  return full * std::pow(std::clamp(E, 0.0, 1.0), 1 / 2.2);
}

std::vector<cv::Mat> rampCaptures(int bits, const std::vector<double>& L, std::uint64_t seed) {
  const double full = double((1 << bits) - 1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.4 * full / 255.0);
  cv::Mat a(120, 160, CV_64F), b(120, 160, CV_64F);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      a.at<double>(y, x) = 0.3 + 0.6 * (x / 160.0) * (0.5 + 0.5 * std::sin(y * 0.1));
      b.at<double>(y, x) = 0.04 * (y / 120.0);
    }
  std::vector<cv::Mat> caps;
  for (double l : L) {
    cv::Mat img(a.size(), bits == 8 ? CV_8U : CV_16U);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        const double z = response(a.at<double>(y, x) * l + b.at<double>(y, x), full) + n(rng);
        if (bits == 8)
          img.at<uchar>(y, x) = cv::saturate_cast<uchar>(z);
        else
          img.at<ushort>(y, x) = cv::saturate_cast<ushort>(z);
      }
    caps.push_back(img);
  }
  return caps;
}

}  // namespace

TEST(CameraResponse, RecoversGammaFromRamp) {
  std::vector<double> L;
  for (int j = 0; j <= 16; ++j) L.push_back(j / 16.0);
  for (int bits : {8, 12, 16}) {
    const auto caps = rampCaptures(bits, L, std::uint64_t(bits));
    auto r = pv::fitCameraResponse(caps, L, bits);
    ASSERT_TRUE(r) << r.error();
    const double full = r->fullScale();
    double worst = 0;
    for (double v = 0.05 * full; v <= 0.95 * full; v += full / 200)
      worst = std::max(worst, std::abs(r->linearize(v) - std::pow(v / full, 2.2)));
    // 8-bit quantisation (plus 0.4 levels of noise) limits the 8-bit fit near black.
    EXPECT_LT(worst, bits == 8 ? 0.02 : 0.01) << bits << " bits";
    EXPECT_LT(r->rms_residual, 0.01);
    // A linear model would be far off: the fit is not trivially passing.
    double lin = 0;
    for (double v = 0.05 * full; v <= 0.95 * full; v += full / 200)
      lin = std::max(lin, std::abs(v / full - std::pow(v / full, 2.2)));
    EXPECT_GT(lin, 0.2);
  }
}

TEST(CameraResponse, RefusesBadRamps) {
  std::vector<double> L{0, 0.5, 1};
  const auto caps = rampCaptures(8, L, 1);
  EXPECT_FALSE(pv::fitCameraResponse(caps, L, 8));  // too few levels
  std::vector<double> L4{0, 0.3, 0.6, 1};
  std::vector<cv::Mat> flat(4, cv::Mat(50, 50, CV_8U, cv::Scalar(0)));
  auto r = pv::fitCameraResponse(flat, L4, 8);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("unclipped"), std::string::npos) << r.error();
  EXPECT_FALSE(pv::fitCameraResponse(caps, L, 7));
}

TEST(Reflectance, AlbedoMapDividesOutGeometryAndResponse) {
  // Wall of albedo 0.8 with the board (albedo 0.4) in front, lit by a projector off to one side.
  const auto scene = procam::test::officeScene(true, 0);
  const pv::CameraModel cam = procam::test::testCamera(320, 240, 300);
  const pv::Pose w2c = procam::test::lookAt({-300, -300, 0}, {0, 250, 2300});
  const cv::Vec3d proj_world(600, -500, 100);
  cv::Mat labels;
  const cv::Mat P = procam::test::renderPointMap(scene, cam, w2c, 0, 1, &labels);
  const cv::Vec3d proj_cam = w2c.apply(proj_world);
  const double full = 255;
  cv::Mat black(P.size(), CV_8U), white(P.size(), CV_8U);
  for (int y = 0; y < P.rows; ++y)
    for (int x = 0; x < P.cols; ++x) {
      const cv::Vec3d p(P.at<cv::Vec3f>(y, x));
      const int l = labels.at<int>(y, x);
      const double albedo = (l >= 2 && l <= 5) ? 0.4 : 0.8;
      // True normal from the labels' geometry would be best; the fitted one is what the
      // pipeline has, so use the same for synthesis and recovery differences to show up only
      // through the response and the fall-off.
      double E = 0.03;
      if (std::isfinite(p[2]) && (l == 0 || l == 2)) {
        const pv::Pose c2w = w2c.inverse();
        const cv::Vec3d nw =
            l == 0 ? cv::Vec3d(0, 0, -1)
                   : cv::Vec3d(0, -std::sin(15 * CV_PI / 180), -std::cos(15 * CV_PI / 180));
        const cv::Vec3d n = c2w.R.t() * nw;
        const cv::Vec3d to = proj_cam - p;
        const double d2 = to.dot(to);
        E += albedo * 2.0e6 * std::abs(n.dot(to)) / std::sqrt(d2) / d2;
      }
      black.at<uchar>(y, x) = cv::saturate_cast<uchar>(response(0.03, full));
      white.at<uchar>(y, x) = cv::saturate_cast<uchar>(response(E, full));
    }
  std::vector<double> L;
  for (int j = 0; j <= 16; ++j) L.push_back(j / 16.0);
  auto resp = pv::fitCameraResponse(rampCaptures(8, L, 3), L, 8);
  ASSERT_TRUE(resp);
  auto refl = pv::reflectanceFromFrames(black, white, *resp);
  ASSERT_TRUE(refl) << refl.error();
  const pv::LocalPlanes planes = pv::fitLocalPlanes(P);
  auto albedo = pv::albedoMap(*refl, P, planes.normals, proj_cam);
  ASSERT_TRUE(albedo) << albedo.error();
  // Interior pixels of wall and board front: albedo ratio 0.5, and uniform over the wall even
  // though the raw reflectance varies with distance and angle.
  std::vector<double> wall, board, raw;
  for (int y = 2; y < P.rows - 2; ++y)
    for (int x = 2; x < P.cols - 2; ++x) {
      const float a = albedo->at<float>(y, x);
      const int l = labels.at<int>(y, x);
      bool interior = std::isfinite(a);
      for (int dy = -2; dy <= 2 && interior; ++dy)
        for (int dx = -2; dx <= 2; ++dx) interior = interior && labels.at<int>(y + dy, x + dx) == l;
      if (!interior) continue;
      if (l == 0) wall.push_back(a), raw.push_back(refl->at<float>(y, x));
      if (l == 2) board.push_back(a);
    }
  ASSERT_GT(wall.size(), 1000u);
  ASSERT_GT(board.size(), 500u);
  auto stats = [](const std::vector<double>& v) {
    double m = 0, s = 0;
    for (double x : v) m += x;
    m /= double(v.size());
    for (double x : v) s += (x - m) * (x - m);
    return std::pair{m, std::sqrt(s / double(v.size())) / m};
  };
  const auto [wm, wcv] = stats(wall);
  const auto [bm, bcv] = stats(board);
  const auto [rm, rcv] = stats(raw);
  EXPECT_NEAR(bm / wm, 0.5, 0.03);
  EXPECT_LT(wcv, 0.02);
  EXPECT_GT(rcv, 0.1) << "the raw reflectance should vary (fall-off), or the test proves nothing";
  // Reflectance on model points: the wall's vertices get the wall's albedo.
  std::vector<cv::Vec3f> verts;
  const pv::Pose c2w = w2c.inverse();
  for (int y = 40; y < 200; y += 20)
    verts.push_back(cv::Vec3f(c2w.apply(cv::Vec3d(P.at<cv::Vec3f>(y, 10)))));
  verts.push_back(cv::Vec3f(c2w.apply(cv::Vec3d(0, 0, -1000))));  // behind the camera: unseen
  std::vector<float> refl_v;
  pv::attachReflectance(verts, *albedo, cam, w2c, refl_v, P);
  ASSERT_EQ(refl_v.size(), verts.size());
  int seen = 0;
  for (std::size_t i = 0; i + 1 < verts.size(); ++i)
    if (std::isfinite(refl_v[i])) {
      EXPECT_NEAR(refl_v[i] / wm, 1.0, 0.05);
      ++seen;
    }
  EXPECT_GT(seen, 3);
  EXPECT_FALSE(std::isfinite(refl_v.back()));
  // Bad input.
  EXPECT_FALSE(pv::reflectanceFromFrames(black, black, *resp));
  EXPECT_FALSE(pv::reflectanceFromFrames(cv::Mat(), white, *resp));
}
