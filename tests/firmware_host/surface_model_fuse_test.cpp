// The fusion rule of one camera pixel (surface_model_fuse.hpp) on hand-made pair points, where the
// right answer is known exactly: weights from the triangulation geometry, the majority over a
// wrong projector, no preference for the nearer of two, and contradicted pixels left out.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware_host/surface_model/surface_model_fuse.hpp"

namespace procam::unit::detail {
namespace {

// A 1x1 map of each point; gap 0.
struct Pairs {
  std::vector<cv::Mat> points, gaps;
  std::vector<PairPoints> pp;

  // A point at depth z on the camera's optical axis.
  void add(double z) {
    points.emplace_back(1, 1, CV_32FC3, cv::Scalar(0, 0, z));
    gaps.emplace_back(1, 1, CV_32F, cv::Scalar(0));
  }
  std::vector<PairPoints> build(const std::vector<cv::Vec3d>& centres, double focal = 900) {
    pp.clear();
    for (std::size_t k = 0; k < points.size(); ++k)
      pp.push_back({&points[k], &gaps[k], centres[k], focal});
    return pp;
  }
};

cv::Vec3f fuse(const std::vector<PairPoints>& pp, const FuseLimits& limits = {}) {
  cv::Mat cam(1, 1, CV_32FC3), world(1, 1, CV_32FC3);
  fusePixels(pp, vision::Pose{}, {}, limits, cam, world);
  return cam.at<cv::Vec3f>(0, 0);
}

TEST(SurfaceModelFuse, DepthSigmaFollowsTheTriangulationAngle) {
  cv::Mat pts(1, 1, CV_32FC3), gap;
  // Projector 1 m to the side of a point 3 m ahead: distance sqrt(10) m, sin of the angle between
  // the rays 1/sqrt(10); sigma along the ray = d * (s/f) / sin = 10 m * 0.4/900 = 4.44 mm.
  const PairPoints side{&pts, &gap, {1000, 0, 0}, 900};
  const double s = depthSigmaMm({0, 0, 3000}, side, 0.4);
  EXPECT_NEAR(s, 10000.0 * 0.4 / 900.0, 1e-6);
  // Twice the baseline: a wider angle, a smaller sigma.
  const PairPoints wide{&pts, &gap, {2000, 0, 0}, 900};
  EXPECT_LT(depthSigmaMm({0, 0, 3000}, wide, 0.4), s);
  // On the camera ray itself: no depth.
  const PairPoints inline_pair{&pts, &gap, {0, 0, -500}, 900};
  EXPECT_TRUE(std::isinf(depthSigmaMm({0, 0, 3000}, inline_pair, 0.4)));
  // Unweighted without a focal length.
  const PairPoints none{&pts, &gap, {1000, 0, 0}, 0};
  EXPECT_EQ(depthSigmaMm({0, 0, 3000}, none, 0.4), 0.0);
}

TEST(SurfaceModelFuse, AgreeingPointsAreAveragedByTheirPrecision) {
  Pairs p;
  p.add(3000);
  p.add(3004);
  // Baselines 2 m and 0.5 m: the first is far more precise, so the mean sits near 3000.
  const auto pp = p.build({{2000, 0, 0}, {500, 0, 0}});
  const double s0 = depthSigmaMm({0, 0, 3000}, pp[0], 0.4);
  const double s1 = depthSigmaMm({0, 0, 3004}, pp[1], 0.4);
  const double w0 = 1 / (s0 * s0), w1 = 1 / (s1 * s1);
  const cv::Vec3f f = fuse(pp);
  EXPECT_NEAR(f[2], (3000 * w0 + 3004 * w1) / (w0 + w1), 1e-3);
  EXPECT_LT(f[2], 3001.0);
}

TEST(SurfaceModelFuse, AWrongProjectorIsOutvotedAndTwoDisagreeingOnesLeaveNoPoint) {
  const cv::Vec3d a{1000, 0, 0}, b{-1000, 0, 0}, c{0, 1000, 0};
  {
    // Two projectors on the floor at 3 m, one on a person 1.5 m nearer.
    Pairs p;
    p.add(3000);
    p.add(3001);
    p.add(1500);
    const cv::Vec3f f = fuse(p.build({a, b, c}));
    EXPECT_NEAR(f[2], 3000.5, 0.6);
  }
  {
    // One against one: depth cannot tell which saw the office as it is (the old rule kept the
    // nearer, the walking person's ghost; the nearer is also the more precise, so precision
    // cannot either).
    Pairs p;
    p.add(3000);
    p.add(1500);
    const cv::Vec3f f = fuse(p.build({a, b}));
    EXPECT_TRUE(std::isnan(f[2])) << f[2];
  }
  {
    // One against one within their noise: a projector nearly in line with the camera (sigma
    // ~0.1 m) agrees with a precise one 100 mm away, and the weights keep the precise depth.
    Pairs p;
    p.add(3000);
    p.add(2900);
    const cv::Vec3d weak{30, 0, 0};
    const cv::Vec3f f = fuse(p.build({cv::Vec3d(2500, 0, 0), weak}));
    EXPECT_NEAR(f[2], 3000, 0.1);
  }
  {
    // A single projector is taken as it is; a pair beyond the gap limit is not used at all.
    Pairs p;
    p.add(2500);
    p.add(1000);
    p.gaps[1].at<float>(0, 0) = 9.0f;
    const cv::Vec3f f = fuse(p.build({a, b}));
    EXPECT_FLOAT_EQ(f[2], 2500.0f);
  }
}

TEST(SurfaceModelFuse, NoiseWithinTheirSigmasIsNotAContradiction) {
  // Two weak pairs (short baselines, sigma ~9 mm each) 15 mm apart: within 3 sigma of their
  // difference, so both count, though the fixed tolerance (6 mm) alone would split them.
  const cv::Vec3d a{400, 0, 0}, b{-400, 0, 0};
  Pairs p;
  p.add(3000);
  p.add(3015);
  const auto pp = p.build({a, b});
  ASSERT_GT(depthSigmaMm({0, 0, 3000}, pp[0], 0.4), 5.0);
  const cv::Vec3f f = fuse(pp);
  EXPECT_NEAR(f[2], 3007.5, 0.5);
}

}  // namespace
}  // namespace procam::unit::detail
