// Device models: distortion round trips, projection and rays, poses, validation (label unit).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "tests/vision/test_lens.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {
namespace {

CameraModel lens(bool rational) {
  return test::distortedLens(rational);
}

TEST(CameraModel, RayAndProjectAreInverseAcrossTheImage) {
  for (bool rational : {false, true}) {
    const CameraModel m = lens(rational);
    double worst = 0;
    for (int y = 0; y < m.size.height; y += 16)
      for (int x = 0; x < m.size.width; x += 16) {
        const cv::Point2d px(x + 0.3, y + 0.7);
        const cv::Vec3d r = m.ray(px);
        const cv::Point2d back = m.project(2345.0 * r);
        worst = std::max(worst, std::hypot(back.x - px.x, back.y - px.y));
      }
    EXPECT_LT(worst, 1e-9) << (rational ? "rational" : "5-coefficient");
  }
}

TEST(CameraModel, ProjectionAgreesWithOpenCv) {
  const CameraModel m = lens(true);
  std::vector<cv::Point3d> X = {{100, -50, 1000}, {-400, 300, 1500}, {10, 20, 800}};
  std::vector<cv::Point2d> ref;
  cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(m.K), m.distortionMat(),
                    ref);
  for (std::size_t i = 0; i < X.size(); ++i) {
    const cv::Point2d p = m.project({X[i].x, X[i].y, X[i].z});
    EXPECT_NEAR(p.x, ref[i].x, 1e-9);
    EXPECT_NEAR(p.y, ref[i].y, 1e-9);
  }
  EXPECT_TRUE(std::isnan(m.project({0, 0, -5}).x));  // behind the device
}

TEST(CameraModel, PosesComposeAndInvert) {
  const Pose a = Pose::fromRodrigues({0.1, -0.2, 0.3}, {10, 20, 30});
  const Pose b = Pose::fromRodrigues({-0.3, 0.05, 0.2}, {-5, 7, 100});
  const cv::Vec3d X(1, 2, 3);
  EXPECT_LT(cv::norm(a.then(b).apply(X) - b.apply(a.apply(X))), 1e-12);
  EXPECT_LT(cv::norm(a.inverse().apply(a.apply(X)) - X), 1e-12);
  EXPECT_LT(cv::norm(a.centreOfTarget() - a.inverse().T), 1e-12);
  EXPECT_NEAR(rotationDifferenceDeg(a.R, a.R), 0, 1e-6);
  EXPECT_TRUE(a.validate("a"));
}

TEST(CameraModel, ValidationNamesTheProblem) {
  CameraModel m = lens(false);
  m.K(0, 0) = 0;
  auto r = m.validate("projector");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("projector"), std::string::npos);
  EXPECT_NE(r.error().find("singular"), std::string::npos) << r.error();
  m = lens(false);
  m.dist[1] = std::nan("");
  EXPECT_FALSE(m.validate("camera"));
  Pose p;
  p.R(0, 0) = 2;
  auto pr = p.validate("pose");
  ASSERT_FALSE(pr);
  EXPECT_NE(pr.error().find("not a rotation"), std::string::npos) << pr.error();
  EXPECT_FALSE(m.setDistortion(cv::Mat::zeros(1, 12, CV_64F)));
  EXPECT_TRUE(m.setDistortion(cv::Mat::zeros(1, 4, CV_64F)));
  EXPECT_EQ(m.dist_count, 4);
}

}  // namespace
}  // namespace procam::vision
