// Several devices: rigid fits, two pairs through a shared board pose, two cameras through one
// projector's codes (label unit).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/device_pose.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {
namespace {

TEST(DevicePose, RigidTransformFromPointsIsExact) {
  const Pose truth = Pose::fromRodrigues({0.2, -0.1, 0.4}, {100, -50, 20});
  std::vector<cv::Vec3d> a, b;
  cv::RNG rng(1);
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(rng.uniform(-500., 500.), rng.uniform(-500., 500.), rng.uniform(500., 1500.));
    b.push_back(truth.apply(a.back()));
  }
  auto p = rigidTransformFromPoints(a, b);
  ASSERT_TRUE(p) << p.error();
  EXPECT_LT(rotationDifferenceDeg(p->R, truth.R), 1e-9);
  EXPECT_LT(cv::norm(p->T - truth.T), 1e-9);
  // Collinear points fix no rotation about their line.
  std::vector<cv::Vec3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_FALSE(rigidTransformFromPoints(line, line));
}

TEST(DevicePose, TwoPairsThroughASharedBoardPose) {
  const BoardSpec board = test::syntheticBoard();
  const Pose a_to_b = Pose::fromRodrigues({0.05, 0.6, -0.02}, {-1500, 30, 400});
  std::vector<Pose> in_a, in_b;
  for (const auto& p : test::syntheticBoardPoses()) {
    in_a.push_back(p);
    in_b.push_back(p.then(a_to_b));
  }
  auto got = relateThroughBoard(board, in_a, in_b);
  ASSERT_TRUE(got) << got.error();
  EXPECT_LT(rotationDifferenceDeg(got->R, a_to_b.R), 1e-9);
  EXPECT_LT(cv::norm(got->T - a_to_b.T), 1e-6);
  // And everything of pair B from pair A's camera.
  const ProCamRig rig = test::syntheticRig();
  const PairRelation rel = relatePairs(rig, rig, *got);
  const cv::Vec3d X(10, 20, 1000);
  EXPECT_LT(cv::norm(rel.camA_to_projB.apply(X) - rig.cam_to_proj.apply(a_to_b.apply(X))), 1e-6);
  EXPECT_LT(cv::norm(rel.projA_to_projB.apply(rig.cam_to_proj.apply(X)) -
                     rig.cam_to_proj.apply(a_to_b.apply(X))),
            1e-6);
  EXPECT_FALSE(relateThroughBoard(board, in_a, {}));
}

// Two cameras see one projector's code on a wall; camera A is calibrated with the projector, B
// has intrinsics only. Matching equal codes gives B's pose.
TEST(DevicePose, SecondCameraThroughTheProjectorsCodes) {
  const ProCamRig rig = test::syntheticRig();
  ProCamRig rig_b = rig;  // same lens, another place
  const Pose a_to_b = Pose::fromRodrigues({0.02, -0.25, 0.01}, {400, -20, 60});
  rig_b.cam_to_proj = a_to_b.inverse().then(rig.cam_to_proj);
  // A wall and a box standing in front of it (camera A's frame), so the points are not all on
  // one plane: each ray stops at the nearer of the two planes.
  const cv::Vec3d n1 = cv::normalize(cv::Vec3d(0.1, -0.05, 1)),
                  n2 = cv::normalize(cv::Vec3d(-0.6, 0.1, 1));
  const double d1 = 1500, d2 = 1250;  // n . X = d
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto decoded = [&](const ProCamRig& r, const Pose& a_to_cam, cv::Mat& col, cv::Mat& row) {
    col = cv::Mat(r.camera.size, CV_32F, nan);
    row = col.clone();
    const Pose cam_to_a = a_to_cam.inverse();
    for (int y = 0; y < col.rows; ++y)
      for (int x = 0; x < col.cols; ++x) {
        const cv::Vec3d o = cam_to_a.T;
        const cv::Vec3d d = cam_to_a.R * r.camera.ray({double(x), double(y)});
        const double t1 = (d1 - n1.dot(o)) / n1.dot(d), t2 = (d2 - n2.dot(o)) / n2.dot(d);
        const double t = (t2 > 0 && t2 < t1) ? t2 : t1;
        const cv::Vec3d X = o + t * d;
        const cv::Point2d q = rig.projector.project(rig.cam_to_proj.apply(X));
        if (!(q.x >= 0 && q.y >= 0 && q.x <= rig.projector.size.width - 1 &&
              q.y <= rig.projector.size.height - 1))
          continue;
        // Integer decoding with two-pixel stripes.
        col.at<float>(y, x) = static_cast<float>(std::floor((q.x + 0.5) / 2) * 2 + 0.5);
        row.at<float>(y, x) = static_cast<float>(std::floor((q.y + 0.5) / 2) * 2 + 0.5);
      }
  };
  cv::Mat col_a, row_a, col_b, row_b, points_a;
  decoded(rig, Pose{}, col_a, row_a);
  decoded(rig_b, a_to_b, col_b, row_b);
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  ASSERT_TRUE(table->triangulate(col_a, row_a, TriangulationAxis::kBoth, points_a));
  auto matches = matchByCodes(col_a, row_a, points_a, col_b, row_b, 2.0);
  ASSERT_TRUE(matches) << matches.error();
  ASSERT_GT(matches->size(), 1000u);
  auto pose = cameraPoseFromCodes(*matches, rig_b.camera);
  ASSERT_TRUE(pose) << pose.error();
  const double rot = rotationDifferenceDeg(pose->R, a_to_b.R);
  const double trans = cv::norm(pose->T - a_to_b.T);
  std::printf("%zu code cells; camera B pose off by %.4f deg, %.3f mm\n", matches->size(), rot,
              trans);
  EXPECT_LT(rot, 0.05);
  EXPECT_LT(trans, 1.0);
  EXPECT_FALSE(cameraPoseFromCodes({}, rig_b.camera));
}

}  // namespace
}  // namespace procam::vision
