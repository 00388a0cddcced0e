// Triangulation: exact ray-plane and ray-ray against known points, the per-pixel table against
// exact triangulation across the working volume, sparse updates, and noisy planes (label unit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/triangulation.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// CTest runs these tests once per ray-ray kernel (PROCAM_TRIANGULATION_KERNEL, see
// tests/vision/triangul_kernel.cmake); where the one asked for does not exist here, every test
// is skipped (exit 77) rather than failed.
class KernelEnvironment : public testing::Environment {
 public:
  void SetUp() override {
    auto k = resolveTriangulationKernel(TriangulationKernel::kAuto);
    if (!k) {
      const char* asked = std::getenv("PROCAM_TRIANGULATION_KERNEL");
      if (asked && std::string(asked) == "avx2") GTEST_SKIP() << k.error();
      FAIL() << k.error();  // a misspelt kernel is an error, not a reason to skip
    }
    std::printf("ray-ray kernel: %s\n", triangulationKernelName(*k));
  }
};
[[maybe_unused]] testing::Environment* const kKernelEnvironment =
    testing::AddGlobalTestEnvironment(new KernelEnvironment);

// A random point seen by both devices, 0.5-5 m away.
struct Truth {
  cv::Vec3d X;
  cv::Point2d cam, proj;
};
std::vector<Truth> randomPoints(const ProCamRig& rig, int n, std::uint64_t seed) {
  cv::RNG rng(seed);
  std::vector<Truth> out;
  while (static_cast<int>(out.size()) < n) {
    const cv::Point2d px(rng.uniform(0.0, rig.camera.size.width - 1.0),
                         rng.uniform(0.0, rig.camera.size.height - 1.0));
    const cv::Vec3d X = rng.uniform(500.0, 5000.0) * rig.camera.ray(px);
    const cv::Point2d q = rig.projector.project(rig.cam_to_proj.apply(X));
    if (!(q.x >= 0 && q.y >= 0 && q.x <= rig.projector.size.width - 1 &&
          q.y <= rig.projector.size.height - 1))
      continue;
    out.push_back({X, px, q});
  }
  return out;
}

TEST(Triangulation, ExactRayRayAndRayPlaneRecoverKnownPoints) {
  const ProCamRig rig = test::syntheticRig();
  const Triangulator tri(rig);
  for (const auto& t : randomPoints(rig, 2000, 1)) {
    auto rr = tri.rayRay(t.cam, t.proj);
    ASSERT_TRUE(rr);
    EXPECT_LT(cv::norm(rr->X - t.X), 1e-6);
    EXPECT_LT(rr->gap_mm, 1e-6);
    auto c = tri.rayPlane(t.cam, t.proj.x, TriangulationAxis::kColumns);
    ASSERT_TRUE(c);
    EXPECT_LT(cv::norm(*c - t.X), 1e-6);
    auto r = tri.rayPlane(t.cam, t.proj.y, TriangulationAxis::kRows);
    ASSERT_TRUE(r);
    EXPECT_LT(cv::norm(*r - t.X), 1e-6);
  }
}

TEST(Triangulation, RayGapIsTheDistanceBetweenSkewRays) {
  const ProCamRig rig = test::syntheticRig();
  const Triangulator tri(rig);
  const auto pts = randomPoints(rig, 1, 2);
  // Moving the projector pixel by one row moves the projector ray off the camera ray; the gap is
  // the distance between the two lines, checked here against a brute-force search.
  const cv::Point2d q = pts[0].proj + cv::Point2d(0, 1);
  auto rr = tri.rayRay(pts[0].cam, q);
  ASSERT_TRUE(rr);
  const cv::Vec3d C = rig.cam_to_proj.centreOfTarget();
  const cv::Vec3d d = rig.cam_to_proj.R.t() * rig.projector.ray(q);
  // Distance from the returned camera-ray point to the projector ray.
  const cv::Vec3d w = rr->X - C;
  const double dist = cv::norm(w - (w.dot(d) / d.dot(d)) * d);
  EXPECT_NEAR(rr->gap_mm, dist, 1e-6);
  EXPECT_GT(rr->gap_mm, 0.1);
}

// Per-pixel maps of the points at random depths, with the exact triangulation of the very same
// float inputs as the reference.
struct VolumeMaps {
  cv::Mat col, row;
};
VolumeMaps volumeMaps(const ProCamRig& rig, std::uint64_t seed) {
  VolumeMaps m{cv::Mat(rig.camera.size, CV_32F, kNaN), cv::Mat(rig.camera.size, CV_32F, kNaN)};
  cv::RNG rng(seed);
  for (int y = 0; y < rig.camera.size.height; ++y)
    for (int x = 0; x < rig.camera.size.width; ++x) {
      const cv::Vec3d X = rng.uniform(500.0, 5000.0) * rig.camera.ray({double(x), double(y)});
      const cv::Point2d q = rig.projector.project(rig.cam_to_proj.apply(X));
      if (!(q.x >= 0 && q.y >= 0 && q.x <= rig.projector.size.width - 1 &&
            q.y <= rig.projector.size.height - 1))
        continue;
      m.col.at<float>(y, x) = static_cast<float>(q.x);
      m.row.at<float>(y, x) = static_cast<float>(q.y);
    }
  return m;
}

// docs/calibration.md's worst table errors (mm) for a rig and seed, each held at 1.5 times: the
// inputs are fixed, so each kernel measures the same on every run. Ray-ray is the only path the
// kernels differ on; NaN: an axis the rig is not tested on.
struct WorstFigures {
  double ray_ray_generic, ray_ray_avx2, columns, rows;
};

// The table against exact triangulation of the same float inputs, every 3rd pixel in both
// directions, for each axis the figures name.
void expectTableMatchesExact(const ProCamRig& rig, std::uint64_t seed, const WorstFigures& fig) {
  const Triangulator tri(rig);
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  std::vector<std::pair<TriangulationAxis, double>> axes = {
      {TriangulationAxis::kBoth,
       table->kernel() == TriangulationKernel::kAvx2 ? fig.ray_ray_avx2 : fig.ray_ray_generic},
      {TriangulationAxis::kColumns, fig.columns},
      {TriangulationAxis::kRows, fig.rows}};
  std::erase_if(axes, [](const auto& a) { return std::isnan(a.second); });
  const cv::Size cells = table->projectorGridCells();
  std::printf("projector grid %dx%d cells (%zu KB)\n", cells.width, cells.height,
              std::size_t(cells.width + 1) * (cells.height + 1) * sizeof(cv::Vec2f) / 1024);
  const VolumeMaps m = volumeMaps(rig, seed);
  for (const auto& [axis, published] : axes) {
    cv::Mat points, gap;
    ASSERT_TRUE(table->triangulate(m.col, m.row, axis, points, &gap));
    double worst = 0;
    int compared = 0, missing = 0;
    for (int y = 0; y < points.rows; y += 3)
      for (int x = 0; x < points.cols; x += 3) {
        const float c = m.col.at<float>(y, x), r = m.row.at<float>(y, x);
        if (std::isnan(c)) continue;
        const cv::Point2d px(x, y);
        std::optional<cv::Vec3d> ref;
        if (axis == TriangulationAxis::kBoth) {
          if (auto rr = tri.rayRay(px, {c, r})) ref = rr->X;
        } else {
          ref = tri.rayPlane(px, axis == TriangulationAxis::kColumns ? c : r, axis);
        }
        const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
        if (!ref || !std::isfinite(p[2])) {
          ++missing;
          continue;
        }
        worst = std::max(worst, cv::norm(cv::Vec3d(p[0], p[1], p[2]) - *ref));
        ++compared;
      }
    std::printf(
        "%s kernel, axis %d: %d pixels, worst table error %.5f mm (published %.4f), %d "
        "invalid\n",
        triangulationKernelName(table->kernel()), static_cast<int>(axis), compared, worst,
        published, missing);
    EXPECT_GT(compared, 50000);  // about half of the camera's view lies in the projector's
    EXPECT_EQ(missing, 0);
    EXPECT_LE(worst, 1.5 * published) << "axis " << static_cast<int>(axis);
  }
}

TEST(Triangulation, TableMatchesExactAcrossWorkingVolume) {
  const ProCamRig rig = test::syntheticRig();
  expectTableMatchesExact(
      rig, 3,
      {.ray_ray_generic = 0.0009, .ray_ray_avx2 = 0.0012, .columns = 0.0003, .rows = 0.0003});
  // For this lens the projector grid is coarse enough to stay in cache (8-pixel cells, 127 KB,
  // where a per-pixel table would be 8 MB).
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  EXPECT_LE(64 * table->projectorGridCells().area(), rig.projector.size.area());
}

// A strong projector lens (barrel distortion of a wide-angle lens, tangential terms, and the
// rational model's k4..k6): the undistortion grid (which refines itself down to one pixel for
// such a lens) must still hold the table to its published figures (the single-axis paths use no
// grid: Newton's method on the depth). Rows alone are left out: on this rig the table or the exact
// solver finds no row solution on ~2% of pixels (1,638 of 81,126 with the Newton rows; a known
// limit, see docs/calibration.md); columns and ray-ray are what scans use.
TEST(Triangulation, TableMatchesExactWithStrongRationalProjectorLens) {
  ProCamRig rig = test::syntheticRig();
  rig.projector.dist = {-0.25, 0.15, 0.001, -0.0015, -0.03, 0.05, -0.02, 0.01};
  rig.projector.dist_count = 8;
  expectTableMatchesExact(rig, 7,
                          {.ray_ray_generic = 0.0023,
                           .ray_ray_avx2 = 0.0021,
                           .columns = 0.0003,
                           .rows = std::numeric_limits<double>::quiet_NaN()});
}

TEST(Triangulation, SparseUpdateRecomputesOnlyTheListedPixels) {
  const ProCamRig rig = test::syntheticRig();
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  VolumeMaps m = volumeMaps(rig, 4);
  cv::Mat points, gap;
  ASSERT_TRUE(table->triangulate(m.col, m.row, TriangulationAxis::kBoth, points, &gap));
  // 1% of the pixels get new codes.
  cv::RNG rng(5);
  std::vector<std::int32_t> changed;
  const int n = rig.camera.size.area();
  for (int i = 0; i < n / 100; ++i) {
    const std::int32_t p = rng.uniform(0, n);
    changed.push_back(p);
    m.col.at<float>(p) += 3.0f;
    m.row.at<float>(p) -= 2.0f;
  }
  cv::Mat before = points.clone();
  ASSERT_TRUE(table->update(m.col, m.row, changed, TriangulationAxis::kBoth, points, &gap));
  cv::Mat full, full_gap;
  ASSERT_TRUE(table->triangulate(m.col, m.row, TriangulationAxis::kBoth, full, &full_gap));
  // Same bits as a full update (NaN compared as NaN), and untouched pixels kept.
  cv::Mat diff = (points != full) & (full == full);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
  int moved = 0;
  for (std::int32_t p : changed)
    if (std::isfinite(full.at<cv::Vec3f>(p)[2]) &&
        cv::norm(full.at<cv::Vec3f>(p) - before.at<cv::Vec3f>(p)) > 0)
      ++moved;
  EXPECT_GT(moved, static_cast<int>(changed.size()) / 2);
  cv::Mat gdiff = (gap != full_gap) & (full_gap == full_gap);
  EXPECT_EQ(cv::countNonZero(gdiff), 0);
  // The same list in image order, with repeats, as a changed-pixel mask scan plus a second
  // report of some pixels makes it: used as it is, same result.
  std::vector<std::int32_t> ordered = changed;
  ordered.insert(ordered.end(), changed.begin(), changed.begin() + 100);
  std::sort(ordered.begin(), ordered.end());
  cv::Mat again = before.clone(), again_gap = full_gap.clone();
  again_gap.setTo(0);
  ASSERT_TRUE(table->update(m.col, m.row, ordered, TriangulationAxis::kBoth, again, &again_gap));
  cv::Mat adiff = (again != full) & (full == full);
  EXPECT_EQ(cv::countNonZero(adiff.reshape(1)), 0);
  int gap_ok = 0;
  for (std::int32_t p : changed)
    gap_ok += again_gap.at<float>(p) == full_gap.at<float>(p) ||
              (std::isnan(again_gap.at<float>(p)) && std::isnan(full_gap.at<float>(p)));
  EXPECT_EQ(gap_ok, static_cast<int>(changed.size()));
  // Single-axis updates agree with a full single-axis pass too.
  cv::Mat cols_full, cols_sparse;
  ASSERT_TRUE(table->triangulate(m.col, m.row, TriangulationAxis::kColumns, cols_full));
  cols_sparse = cols_full.clone();
  for (std::int32_t p : changed) cols_sparse.at<cv::Vec3f>(p) = cv::Vec3f(1, 2, 3);
  ASSERT_TRUE(table->update(m.col, m.row, changed, TriangulationAxis::kColumns, cols_sparse));
  cv::Mat cdiff = (cols_sparse != cols_full) & (cols_full == cols_full);
  EXPECT_EQ(cv::countNonZero(cdiff.reshape(1)), 0);
  // Bad indices are refused without touching the output.
  const std::int32_t bad[] = {n};
  EXPECT_FALSE(table->update(m.col, m.row, bad, TriangulationAxis::kBoth, points, &gap));
}

TEST(Triangulation, MapsThatDoNotMatchTheCalibrationAreRefused) {
  const ProCamRig rig = test::syntheticRig();
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  cv::Mat small(100, 120, CV_32F, cv::Scalar(5)), points;
  auto r = table->triangulate(small, small, TriangulationAxis::kBoth, points);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("120x100"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("1280x1024"), std::string::npos) << r.error();
  cv::Mat wrong_type(rig.camera.size, CV_64F, cv::Scalar(5));
  EXPECT_FALSE(table->triangulate(wrong_type, wrong_type, TriangulationAxis::kBoth, points));
  ProCamRig no_proj = rig;
  no_proj.projector.size = {};
  auto t2 = TriangulationTable::build(no_proj);
  ASSERT_FALSE(t2);
  EXPECT_NE(t2.error().find("projector size"), std::string::npos) << t2.error();
}

// A plane seen with decoding noise of sigma pixels on both projector axes: the fitted plane is
// the true one within its statistical bound, and the scatter about it matches the noise
// propagated through the geometry.
TEST(Triangulation, NoisyPlaneIsWithinItsNoiseBound) {
  const ProCamRig rig = test::syntheticRig();
  const Triangulator tri(rig);
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  const cv::Vec3d n0 = cv::normalize(cv::Vec3d(0.2, -0.3, -1.0));
  const double d0 = n0.dot(cv::Vec3d(0, 0, 1500));  // n . X = d
  const double sigma = 0.2;
  cv::Mat col(rig.camera.size, CV_32F, kNaN), row = col.clone();
  cv::RNG rng(6);
  double predicted_var = 0;
  int n = 0;
  for (int y = 0; y < col.rows; y += 2)
    for (int x = 0; x < col.cols; x += 2) {
      const cv::Vec3d r = rig.camera.ray({double(x), double(y)});
      const cv::Vec3d X = (d0 / n0.dot(r)) * r;
      const cv::Point2d q = rig.projector.project(rig.cam_to_proj.apply(X));
      if (!(q.x >= 1 && q.y >= 1 && q.x <= rig.projector.size.width - 2 &&
            q.y <= rig.projector.size.height - 2))
        continue;
      // Propagated variance of the distance to the plane (numerical derivatives).
      const auto at = [&](cv::Point2d p) { return tri.rayRay({double(x), double(y)}, p)->X; };
      const double dc = n0.dot(at(q + cv::Point2d(0.01, 0)) - at(q - cv::Point2d(0.01, 0))) / 0.02;
      const double dr = n0.dot(at(q + cv::Point2d(0, 0.01)) - at(q - cv::Point2d(0, 0.01))) / 0.02;
      predicted_var += sigma * sigma * (dc * dc + dr * dr);
      ++n;
      col.at<float>(y, x) = static_cast<float>(q.x + rng.gaussian(sigma));
      row.at<float>(y, x) = static_cast<float>(q.y + rng.gaussian(sigma));
    }
  ASSERT_GT(n, 50000);
  const double predicted_rms = std::sqrt(predicted_var / n);
  cv::Mat points;
  ASSERT_TRUE(table->triangulate(col, row, TriangulationAxis::kBoth, points));
  std::vector<cv::Vec3d> pts;
  for (int y = 0; y < col.rows; y += 2)
    for (int x = 0; x < col.cols; x += 2) {
      const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
      if (std::isfinite(p[2])) pts.emplace_back(p[0], p[1], p[2]);
    }
  ASSERT_EQ(static_cast<int>(pts.size()), n);
  cv::Vec3d c(0, 0, 0);
  for (const auto& p : pts) c += p;
  c *= 1.0 / double(pts.size());
  cv::Mat A(static_cast<int>(pts.size()), 3, CV_64F);
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) A.at<double>(static_cast<int>(i), k) = pts[i][k] - c[k];
  cv::Mat w, u, vt;
  cv::SVD::compute(A, w, u, vt);
  cv::Vec3d nf(vt.at<double>(2, 0), vt.at<double>(2, 1), vt.at<double>(2, 2));
  if (nf.dot(n0) < 0) nf = -nf;
  const double rms = w.at<double>(2) / std::sqrt(double(pts.size()));
  const double angle_deg = std::acos(std::min(1.0, nf.dot(n0))) * 180 / CV_PI;
  const double offset = n0.dot(c) - d0;  // the centroid's distance to the true plane
  std::printf("plane: rms %.4f mm (predicted %.4f), normal off by %.5f deg, offset %.5f mm\n", rms,
              predicted_rms, angle_deg, offset);
  EXPECT_NEAR(rms, predicted_rms, 0.1 * predicted_rms);
  // Centroid: standard error predicted_rms / sqrt(n); allow 5 of them.
  EXPECT_LT(std::abs(offset), 5 * predicted_rms / std::sqrt(double(n)));
  EXPECT_LT(angle_deg, 0.01);
}

}  // namespace
}  // namespace procam::vision
