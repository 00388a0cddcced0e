// Registration of two cameras' depth maps (vision/registration, icp): from shared projector codes
// with no prior, from an approximate pose 2 cm and 2 degrees off, merging without doubled
// surfaces, and clear errors instead of wrong transforms.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/vision/model_scene.hpp"
#include "vision/icp_kdtree.hpp"
#include "vision/registration.hpp"

namespace pv = procam::vision;
using procam::test::lookAt;

namespace {

// Two cameras near the ceiling, 1.2 m apart, each looking at its own half of the office: about a
// third of what each sees is seen by the other. One projector between them.
struct Rig {
  pv::Pose w2a = lookAt({-350, -300, 0}, {-600, 250, 2300});
  pv::Pose w2b = lookAt({350, -280, 40}, {600, 250, 2300});
  pv::Pose w2p = lookAt({0, -400, 0}, {0, 250, 2300});
  pv::CameraModel cam = procam::test::testCamera(320, 240, 400);
  pv::CameraModel proj = procam::test::testCamera(1024, 768, 900);
  pv::Pose truth() const { return w2a.inverse().then(w2b); }  // camera A -> camera B
};

pv::CodedView view(const Rig& rig, const pv::Pose& w2c, double sigma, std::uint64_t seed) {
  const auto v = procam::test::renderCodes(procam::test::officeScene(), rig.cam, w2c, rig.proj,
                                           rig.w2p, sigma, 0.1, seed);
  return {v.col, v.row, v.points};
}

// RMS over A's points of the distance between where the estimate and the truth put them.
double poseError(const pv::Pose& est, const pv::Pose& truth, const pv::PointCloud& a) {
  double s2 = 0;
  for (const auto& p : a.points)
    s2 += std::pow(cv::norm(est.apply(cv::Vec3d(p)) - truth.apply(cv::Vec3d(p))), 2);
  return std::sqrt(s2 / double(a.points.size()));
}

pv::Pose perturb(const pv::Pose& p, double mm, double deg) {
  const cv::Vec3d axis = cv::normalize(cv::Vec3d(0.3, -0.8, 0.5));
  const pv::Pose d = pv::Pose::fromRodrigues(axis * (deg * CV_PI / 180.0),
                                             cv::normalize(cv::Vec3d(1, 0.5, -0.7)) * mm);
  return p.then(d);
}

double overlapFraction(const pv::PointCloud& a_in_b, const pv::PointCloud& b) {
  const pv::KdTree tree(b.points);
  std::size_t n = 0;
  for (const auto& p : a_in_b.points) n += tree.nearest(p, 5.f) >= 0;
  return double(n) / double(a_in_b.points.size());
}

}  // namespace

TEST(Registration, FromSharedCodesWithoutPrior) {
  const Rig rig;
  const auto a = view(rig, rig.w2a, 0.2, 1), b = view(rig, rig.w2b, 0.2, 2);
  auto r = pv::registerFromCodes(a, b);
  ASSERT_TRUE(r) << r.error();
  const pv::PointCloud ca = pv::cloudFromPointMap(a.points);
  const double err = poseError(r->a_to_b, rig.truth(), ca);
  EXPECT_LT(err, 0.5);
  EXPECT_GT(r->code_inliers, 100u);
  EXPECT_LT(r->icp.plane_rms_mm, 1.0);
  // The scene really has about a third of overlap.
  pv::PointCloud moved = ca;
  pv::transformCloud(moved, rig.truth().R, rig.truth().T);
  const double overlap = overlapFraction(moved, pv::cloudFromPointMap(b.points));
  EXPECT_GT(overlap, 0.2);
  EXPECT_LT(overlap, 0.5);
  std::printf(
      "codes: %zu cells, %zu inliers (%.2f mm), ICP plane rms %.3f mm over %zu pairs, %.0f%% "
      "overlap, error %.3f mm\n",
      r->code_pairs, r->code_inliers, r->code_rms_mm, r->icp.plane_rms_mm, r->icp.pairs,
      100 * overlap, err);
}

TEST(Registration, IcpFromPoseTwoCentimetresTwoDegreesOff) {
  const Rig rig;
  const auto a = view(rig, rig.w2a, 0.2, 3), b = view(rig, rig.w2b, 0.2, 4);
  const pv::PointCloud ca = pv::cloudFromPointMap(a.points), cb = pv::cloudFromPointMap(b.points);
  const pv::Pose start = perturb(rig.truth(), 20, 2);
  ASSERT_GT(poseError(start, rig.truth(), ca), 20.0);
  auto r = pv::registerClouds(ca, cb, start);
  ASSERT_TRUE(r) << r.error();
  const double err = poseError(r->a_to_b, rig.truth(), ca);
  EXPECT_LT(err, 0.5);
  EXPECT_TRUE(r->icp.converged);
  std::printf("icp: %d iterations, rms %.3f mm, plane rms %.3f mm, error %.3f mm\n",
              r->icp.iterations, r->icp.rms_mm, r->icp.plane_rms_mm, err);
}

// docs/surface_model.md's ICP figures, on vision_registration_bench's case (100 iterations at
// most): point-to-plane converges to 0.15 mm in 11 iterations, held at 1.5x (0.225 mm, 16
// iterations); point-to-point from the same start does not converge in 100 and stays 24.7 mm
// off, held within 1.5x of that either way (the comparison the page draws, not our error).
TEST(Registration, TheBenchmarksIcpFiguresAreHeld) {
  const auto& d = procam::test::figureRegistrationCase();
  auto run = [&](pv::IcpMetric metric) {
    pv::RegistrationOptions o;
    o.icp.metric = metric;
    o.icp.max_iterations = 100;
    return pv::registerClouds(d.a, d.b, d.start, o);
  };
  const auto plane = run(pv::IcpMetric::kPointToPlane);
  ASSERT_TRUE(plane) << plane.error();
  const double plane_err = poseError(plane->a_to_b, d.truth, d.a);
  std::printf("point-to-plane: %d iterations, converged %d, error %.3f mm\n", plane->icp.iterations,
              int(plane->icp.converged), plane_err);
  EXPECT_TRUE(plane->icp.converged);
  EXPECT_LE(plane_err, 0.225) << "published 0.15 mm";
  EXPECT_LE(plane->icp.iterations, 16) << "published 11 iterations";

  const auto point = run(pv::IcpMetric::kPointToPoint);
  ASSERT_TRUE(point) << point.error();
  const double point_err = poseError(point->a_to_b, d.truth, d.a);
  std::printf("point-to-point: %d iterations, converged %d, error %.3f mm\n", point->icp.iterations,
              int(point->icp.converged), point_err);
  EXPECT_FALSE(point->icp.converged);
  EXPECT_GT(point_err, 24.7 / 1.5);
  EXPECT_LT(point_err, 24.7 * 1.5);
}

TEST(Registration, MergedModelHasNoDoubledSurfaces) {
  const Rig rig;
  const auto a = view(rig, rig.w2a, 0.2, 5), b = view(rig, rig.w2b, 0.2, 6);
  auto r = pv::registerFromCodes(a, b);
  ASSERT_TRUE(r) << r.error();
  pv::PointCloud model = pv::cloudFromPointMap(b.points);
  pv::PointCloud add = pv::cloudFromPointMap(a.points);
  pv::transformCloud(add, r->a_to_b.R, r->a_to_b.T);
  const pv::PointCloud only_b = model;
  const std::size_t fused = pv::mergeInto(model, add);
  EXPECT_GT(fused, add.size() / 5);
  EXPECT_EQ(model.size(), only_b.size() + add.size() - fused);
  // Where the views overlap the merged density equals one view's, not two.
  const pv::KdTree tb(only_b.points), tm(model.points), ta(add.points);
  std::vector<int> nn;
  double single = 0, merged = 0;
  int n = 0;
  for (std::size_t i = 0; i < only_b.size(); i += 97) {
    const cv::Vec3f& p = only_b.points[i];
    if (ta.nearest(p, 3.f) < 0) continue;  // outside the overlap
    tb.radius(p, 15.f, nn);
    single += double(nn.size());
    tm.radius(p, 15.f, nn);
    merged += double(nn.size());
    ++n;
  }
  ASSERT_GT(n, 50);
  EXPECT_LT(merged / single, 1.3) << "overlap would hold about twice the points if doubled";
}

TEST(Registration, RefusesCloudsWithoutOverlap) {
  const Rig rig;
  const auto a = view(rig, rig.w2a, 0.2, 7);
  pv::PointCloud ca = pv::cloudFromPointMap(a.points), far = ca;
  for (auto& p : far.points) p += cv::Vec3f(5000, 0, 0);
  auto r = pv::registerClouds(ca, far, pv::Pose{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("do not overlap"), std::string::npos) << r.error();
  // Codes from two different projectors (here: one camera's codes shifted) have no consistent
  // transform; so do empty maps.
  pv::CodedView b = view(rig, rig.w2b, 0.2, 8);
  cv::Mat shuffled = b.points.clone();
  cv::RNG rng(1);
  for (int y = 0; y < shuffled.rows; ++y)
    for (int x = 0; x < shuffled.cols; ++x)
      shuffled.at<cv::Vec3f>(y, x) =
          b.points.at<cv::Vec3f>(rng.uniform(0, b.points.rows), rng.uniform(0, b.points.cols));
  b.points = shuffled;
  auto rc = pv::registerFromCodes(a, b);
  EXPECT_FALSE(rc);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pv::CodedView empty{cv::Mat(240, 320, CV_32F, nan), cv::Mat(240, 320, CV_32F, nan),
                      cv::Mat(240, 320, CV_32FC3, cv::Scalar::all(nan))};
  auto re = pv::registerFromCodes(a, empty);
  ASSERT_FALSE(re);
  EXPECT_NE(re.error().find("shared code cells"), std::string::npos) << re.error();
  EXPECT_FALSE(pv::registerFromCodes(a, pv::CodedView{}));
  EXPECT_FALSE(pv::registerClouds(pv::PointCloud{}, ca, pv::Pose{}));
}
