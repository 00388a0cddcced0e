// The lens written for automatic differentiation (vision/camera_model_autodiff.hpp) against
// CameraModel: the same pixels and rays, and derivatives that match central differences of
// CameraModel itself; and the unit bundle's hand-chained code Jacobian against automatic
// differentiation of the same residual (label unit). The refinements' figures rest on these.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/vision/test_lens.hpp"
#include "vision/calib_rig_bundle_residuals.hpp"
#include "vision/camera_model.hpp"
#include "vision/camera_model_autodiff.hpp"

namespace procam::vision {
namespace {

namespace ad = autodiff;
using Jet = ceres::Jet<double, ad::kIntrinsics>;

CameraModel lens(bool rational) {
  return test::distortedLens(rational);
}

const double* rationalOf(const CameraModel& m) {
  return m.dist_count == 8 ? &m.dist[5] : nullptr;
}

TEST(CameraModelAutodiff, ProjectsAndBackProjectsLikeCameraModel) {
  for (bool rational : {false, true}) {
    const CameraModel m = lens(rational);
    const ad::Intrinsics p = ad::packIntrinsics(m);
    double worst_px = 0, worst_ray = 0;
    for (int y = 0; y < m.size.height; y += 40)
      for (int x = 0; x < m.size.width; x += 40) {
        const cv::Point2d px(x + 0.3, y + 0.7);
        const cv::Vec3d want_ray = m.ray(px);
        double r[3];
        ASSERT_TRUE(ad::ray(p.data(), rationalOf(m), m, px, r));
        worst_ray = std::max(worst_ray, std::hypot(r[0] - want_ray[0], r[1] - want_ray[1]));
        const cv::Vec3d X = 1500.0 * want_ray + cv::Vec3d(3, -2, 40);
        const cv::Point2d want = m.project(X);
        double q[2];
        ASSERT_TRUE(ad::project(p.data(), rationalOf(m), &X[0], q));
        worst_px = std::max(worst_px, std::hypot(q[0] - want.x, q[1] - want.y));
      }
    EXPECT_LT(worst_px, 1e-9);
    EXPECT_LT(worst_ray, 1e-12);
    const double behind[3] = {0, 0, -1};
    double q[2];
    EXPECT_FALSE(ad::project(p.data(), rationalOf(m), behind, q));
  }
}

// d(ray)/d(intrinsics): the implicit-function step against differences of CameraModel::ray.
TEST(CameraModelAutodiff, RayDerivativesMatchDifferencesOfCameraModel) {
  for (bool rational : {false, true}) {
    const CameraModel m = lens(rational);
    const ad::Intrinsics p = ad::packIntrinsics(m);
    Jet pj[ad::kIntrinsics];
    for (int i = 0; i < ad::kIntrinsics; ++i) pj[i] = Jet(p[i], i);
    for (const cv::Point2d px :
         {cv::Point2d(20.5, 30.25), cv::Point2d(640, 480), cv::Point2d(1250.75, 900.5)}) {
      Jet r[3];
      ASSERT_TRUE(ad::ray(pj, rationalOf(m), m, px, r));
      for (int i = 0; i < ad::kIntrinsics; ++i) {
        const double h = 1e-6 * (1 + std::abs(p[i]));
        ad::Intrinsics lo = p, hi = p;
        lo[i] -= h;
        hi[i] += h;
        const cv::Vec3d a = ad::unpackIntrinsics(m, lo).ray(px);
        const cv::Vec3d b = ad::unpackIntrinsics(m, hi).ray(px);
        for (int k = 0; k < 2; ++k) {
          const double diff = (b[k] - a[k]) / (2 * h);
          EXPECT_NEAR(r[k].v[i], diff, 1e-6 * (1 + std::abs(diff)))
              << "d ray[" << k << "] / d p[" << i << "] at " << px;
        }
      }
    }
  }
}

// A pose block moves points as Pose does, and the board plane is met where Pose says.
TEST(CameraModelAutodiff, PosesAndBoardPlaneAgreeWithPose) {
  const Pose pose = Pose::fromRodrigues({0.3, -0.2, 0.1}, {10, -20, 900});
  const ad::PoseParams v = ad::packPose(pose);
  const double X[3] = {12.5, -7.25, 3};
  double out[3], back[3];
  ad::transform(v.data(), X, out);
  const cv::Vec3d want = pose.apply({X[0], X[1], X[2]});
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], want[i], 1e-9);
  ad::transformInverse(v.data(), out, back);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], X[i], 1e-9);
  // A ray from the origin through a board point returns that point.
  const cv::Vec3d on_board = pose.apply({40, 25, 0});
  const double origin[3] = {0, 0, 0};
  const double dir[3] = {on_board[0] / on_board[2], on_board[1] / on_board[2], 1};
  double hit[3];
  ASSERT_TRUE(ad::hitBoard(v.data(), origin, dir, hit));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(hit[i], on_board[i], 1e-9);
  // A ray along the board's plane meets it nowhere.
  const cv::Vec3d along = pose.R * cv::Vec3d(1, 0, 0);
  EXPECT_FALSE(ad::hitBoard(v.data(), origin, &along[0], hit));
}

// The bundle's code residual: CodeCost's chained Jacobian equals Ceres's automatic
// differentiation of CodeResidual, block by block, with and without rational terms.
TEST(CameraModelAutodiff, ChainedCodeJacobianEqualsAutomaticDifferentiation) {
  namespace br = bundle_residuals;
  for (bool rational : {false, true}) {
    const CameraModel cam_model = lens(rational);
    CameraModel proj_model = lens(false);
    proj_model.K = cv::Matx33d(900, 0, 400, 0, 905, 300, 0, 0, 1);
    proj_model.dist = {0.02, -0.01, 0, 0, 0, 0, 0, 0};
    // A board 1.5 m in front of the camera, the projector 300 mm to its side.
    const ad::PoseParams board =
        ad::packPose(Pose::fromRodrigues({0.1, 0.2, -0.05}, {-50, 30, 1500}));
    const ad::PoseParams cam_pose =
        ad::packPose(Pose::fromRodrigues({0.02, -0.03, 0.01}, {5, -3, 2}));
    const ad::PoseParams proj_pose =
        ad::packPose(Pose::fromRodrigues({-0.01, 0.12, 0.02}, {-300, 10, 20}));
    const ad::Intrinsics cam = ad::packIntrinsics(cam_model), proj = ad::packIntrinsics(proj_model);
    const br::Rational cam_rational(cam_model), proj_rational(proj_model);
    const br::CodeResidual residual{
        cv::Point2d(700.25, 420.5), cv::Point2f(410.5, 290.25), 2.5, &cam_model,
        cam_rational.get(),         proj_rational.get()};
    const double* params[5] = {board.data(), cam_pose.data(), cam.data(), proj_pose.data(),
                               proj.data()};
    const int sizes[5] = {6, 6, 9, 6, 9};
    double jac_a[5][18], jac_b[5][18], ra[2], rb[2];
    double* ja[5] = {jac_a[0], jac_a[1], jac_a[2], jac_a[3], jac_a[4]};
    double* jb[5] = {jac_b[0], jac_b[1], jac_b[2], jac_b[3], jac_b[4]};
    const br::CodeCost chained(residual);
    ceres::AutoDiffCostFunction<br::CodeResidual, 2, 6, 6, 9, 6, 9> automatic(
        new br::CodeResidual(residual));
    ASSERT_TRUE(chained.Evaluate(params, ra, ja));
    ASSERT_TRUE(automatic.Evaluate(params, rb, jb));
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(ra[k], rb[k], 1e-9);
    for (int b = 0; b < 5; ++b)
      for (int i = 0; i < 2 * sizes[b]; ++i)
        EXPECT_NEAR(jac_a[b][i], jac_b[b][i], 1e-7 * (1 + std::abs(jac_b[b][i])))
            << "block " << b << " entry " << i << (rational ? " (rational)" : "");
    // Residual only: the same values.
    double rc[2];
    ASSERT_TRUE(chained.Evaluate(params, rc, nullptr));
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(rc[k], rb[k], 1e-9);
  }
}

}  // namespace
}  // namespace procam::vision
