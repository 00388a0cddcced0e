// The triangulation table's two ray-ray kernels (generic universal intrinsics, AVX2+FMA) against
// each other on every pixel of full maps and on sparse lists, and both against exact
// triangulation (label unit). Skipped where the AVX2 kernel is not available.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/triangulation.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// How far the kernels may differ: the generic kernel keeps v = q x T and the dot products in
// double, the AVX2 kernel computes them in float from a double u = a x q (see
// vision/triangulation_avx2.cpp). Between u and X the AVX2 chain has about ten float roundings
// more than the generic one (u, v, two dot products, the quotient, r and X), each at most 6e-8 of
// its value, and, because u and v are nearly parallel, none is amplified by cancellation: at most
// 6e-7 of the distance (3 um at 5 m; the largest seen is 3.6e-7). What the tolerance must catch is
// precision lost before the cross product: q or r rounded to float moves the depth by up to
// (z / baseline) 3e-8 of it a rounding, 5e-7 at 5 m on this rig's 300 mm baseline (2e-6 on a
// 75 mm one); a kernel with the ray arithmetic all in float differs by 8-9e-7 here.
constexpr double kRelativeTolerance = 6e-7;
// That holds while u and v are nearly parallel: the sine of the angle between them is about
// gap / |T|. Correspondences whose rays miss each other by more than 5 mm (the surface model
// drops those over 4 mm) are not points of any surface; for them (here the injected wrong codes,
// rays 0.3 m apart) only the validity must agree.
constexpr double kPlausibleGap = 5.0;
// The gap |T . u| / |u| is a quality figure; in float, T . u loses about 6e-8 |T| |u| a rounding
// (|T| = 300 mm here: 2e-5 mm). 1e-4 mm allows five such roundings; the all-float kernel above
// is off by 2e-4 mm.
constexpr double kGapTolerance = 1e-4;

std::optional<TriangulationTable> table(const ProCamRig& rig, TriangulationKernel k) {
  auto t = TriangulationTable::build(rig, k);
  if (!t) {
    ADD_FAILURE() << t.error();
    return std::nullopt;
  }
  EXPECT_EQ(t->kernel(), k);
  return std::move(*t);
}

bool avx2Available() {
  return resolveTriangulationKernel(TriangulationKernel::kAvx2).has_value();
}

// Maps over the whole camera image: points at random depths 0.5-5 m, their projector pixels
// moved by up to `noise` pixels off the true correspondence (so the rays are skew and the gap is
// not zero), and a share of invalid entries: NaN, negative, past the image, or on its border.
struct Maps {
  cv::Mat col, row;
};
Maps noisyMaps(const ProCamRig& rig, double noise, std::uint64_t seed) {
  Maps m{cv::Mat(rig.camera.size, CV_32F, kNaN), cv::Mat(rig.camera.size, CV_32F, kNaN)};
  cv::RNG rng(seed);
  const float maxx = float(rig.projector.size.width - 1),
              maxy = float(rig.projector.size.height - 1);
  for (int y = 0; y < rig.camera.size.height; ++y)
    for (int x = 0; x < rig.camera.size.width; ++x) {
      const cv::Vec3d X = rng.uniform(500.0, 5000.0) * rig.camera.ray({double(x), double(y)});
      const cv::Point2d q = rig.projector.project(rig.cam_to_proj.apply(X));
      float c = static_cast<float>(q.x + rng.uniform(-noise, noise));
      float r = static_cast<float>(q.y + rng.uniform(-noise, noise));
      switch (rng.uniform(0, 50)) {
        case 0:
          c = kNaN;
          break;
        case 1:
          r = -0.5f;
          break;
        case 2:
          c = maxx + 0.01f;
          break;
        case 3:
          c = 0.0f;
          break;
        case 4:
          r = maxy;
          break;
        default:
          break;
      }
      m.col.at<float>(y, x) = c;
      m.row.at<float>(y, x) = r;
    }
  return m;
}

struct Agreement {
  int compared = 0, implausible = 0, nan_mismatch = 0, outside = 0, gap_outside = 0;
  double worst_rel = 0, worst_gap = 0;
};

void compare(const cv::Vec3f& a, const cv::Vec3f& b, float ga, float gb, Agreement& s) {
  const bool na = !std::isfinite(a[2]), nb = !std::isfinite(b[2]);
  if (na || nb) {
    s.nan_mismatch += na != nb;
    s.nan_mismatch += std::isnan(ga) != std::isnan(gb);
    return;
  }
  if (gb > kPlausibleGap) {
    ++s.implausible;
    return;
  }
  ++s.compared;
  const double d = cv::norm(cv::Vec3d(a - b)), len = cv::norm(cv::Vec3d(a));
  s.worst_rel = std::max(s.worst_rel, d / len);
  s.outside += d > kRelativeTolerance * len;
  const double dg = std::abs(double(ga) - double(gb));
  s.worst_gap = std::max(s.worst_gap, dg);
  s.gap_outside += dg > kGapTolerance;
}

void expectAgreement(const Agreement& s, const char* what, int at_least) {
  std::printf(
      "%s: %d points (and %d with a gap over %.0f mm), worst difference %.3g of the "
      "distance, gap %.3g mm\n",
      what, s.compared, s.implausible, kPlausibleGap, s.worst_rel, s.worst_gap);
  EXPECT_GE(s.compared, at_least) << what;
  EXPECT_EQ(s.nan_mismatch, 0) << what;
  EXPECT_EQ(s.outside, 0) << what;
  EXPECT_EQ(s.gap_outside, 0) << what;
}

// Full maps, then a sparse list in random order with repeats, through both kernels.
void expectKernelsAgree(const ProCamRig& rig, std::uint64_t seed) {
  auto generic = table(rig, TriangulationKernel::kGeneric);
  auto avx2 = table(rig, TriangulationKernel::kAvx2);
  ASSERT_TRUE(generic && avx2);
  Maps m = noisyMaps(rig, 2.0, seed);
  cv::Mat pg, gg, pa, ga;
  ASSERT_TRUE(generic->triangulate(m.col, m.row, TriangulationAxis::kBoth, pg, &gg));
  ASSERT_TRUE(avx2->triangulate(m.col, m.row, TriangulationAxis::kBoth, pa, &ga));
  Agreement full;
  for (int i = 0; i < rig.camera.size.area(); ++i)
    compare(pg.at<cv::Vec3f>(i), pa.at<cv::Vec3f>(i), gg.at<float>(i), ga.at<float>(i), full);
  // About half of the view lies in the projector's image, less the invalid entries.
  expectAgreement(full, "full map", rig.camera.size.area() / 3);
  // A gap well above zero somewhere: the noise made the rays skew.
  double max_gap = 0;
  cv::Mat gaps = gg.clone();
  cv::patchNaNs(gaps, 0);
  cv::minMaxLoc(gaps, nullptr, &max_gap);
  EXPECT_GT(max_gap, 1.0);

  // 2% of the pixels get new codes; the list is in random order and names some pixels twice.
  cv::RNG rng(seed + 1);
  std::vector<std::int32_t> changed;
  const int n = rig.camera.size.area();
  for (int i = 0; i < n / 50; ++i) changed.push_back(rng.uniform(0, n));
  for (int i = 0; i < 100; ++i) changed.push_back(changed[static_cast<std::size_t>(i) * 7]);
  for (std::int32_t p : changed) {
    m.col.at<float>(p) += 3.0f;
    m.row.at<float>(p) -= 2.0f;
  }
  ASSERT_TRUE(generic->update(m.col, m.row, changed, TriangulationAxis::kBoth, pg, &gg));
  ASSERT_TRUE(avx2->update(m.col, m.row, changed, TriangulationAxis::kBoth, pa, &ga));
  Agreement sparse;
  for (std::int32_t p : changed)
    compare(pg.at<cv::Vec3f>(p), pa.at<cv::Vec3f>(p), gg.at<float>(p), ga.at<float>(p), sparse);
  // Half of the listed pixels are valid, and a row moved by two pixels puts far points' rays
  // more than 5 mm apart: about a quarter remain to compare.
  expectAgreement(sparse, "sparse list", static_cast<int>(changed.size()) / 5);
  // The AVX2 kernel's sparse results are its full pass's bits.
  cv::Mat fa, fga;
  ASSERT_TRUE(avx2->triangulate(m.col, m.row, TriangulationAxis::kBoth, fa, &fga));
  cv::Mat diff = (pa != fa) & (fa == fa);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
  cv::Mat gdiff = (ga != fga) & (fga == fga);
  EXPECT_EQ(cv::countNonZero(gdiff), 0);
  // And one pixel at a time, as point() gives it.
  for (int k = 0; k < 2000; ++k) {
    const int p = rng.uniform(0, n), x = p % rig.camera.size.width, y = p / rig.camera.size.width;
    float g = 0;
    const cv::Vec3f one =
        avx2->point(x, y, m.col.at<float>(p), m.row.at<float>(p), TriangulationAxis::kBoth, &g);
    const cv::Vec3f f = fa.at<cv::Vec3f>(p);
    for (int c = 0; c < 3; ++c)
      ASSERT_TRUE(one[c] == f[c] || (std::isnan(one[c]) && std::isnan(f[c]))) << p;
    ASSERT_TRUE(g == fga.at<float>(p) || (std::isnan(g) && std::isnan(fga.at<float>(p)))) << p;
  }
}

TEST(TriangulationKernel, KernelsAgreeOnEveryPixelAndSparseList) {
  if (!avx2Available()) GTEST_SKIP() << "no AVX2+FMA kernel in this build or CPU";
  expectKernelsAgree(test::syntheticRig(), 11);
}

TEST(TriangulationKernel, KernelsAgreeWithStrongRationalProjectorLens) {
  if (!avx2Available()) GTEST_SKIP() << "no AVX2+FMA kernel in this build or CPU";
  ProCamRig rig = test::syntheticRig();
  rig.projector.dist = {-0.25, 0.15, 0.001, -0.0015, -0.03, 0.05, -0.02, 0.01};
  rig.projector.dist_count = 8;
  expectKernelsAgree(rig, 12);
}

// A camera width that is no multiple of eight (the image cropped: same intrinsics), so each row
// ends in a partial group of the AVX2 kernel; both kernels hold 0.01 mm against exact
// triangulation there too (every pixel of the last eight columns and a sample elsewhere).
TEST(TriangulationKernel, RowEndsAgreeAndHoldTheErrorBound) {
  if (!avx2Available()) GTEST_SKIP() << "no AVX2+FMA kernel in this build or CPU";
  ProCamRig rig = test::syntheticRig();
  rig.camera.size = {1277, 1021};
  expectKernelsAgree(rig, 13);
  const Triangulator tri(rig);
  const Maps m = noisyMaps(rig, 0.0, 14);
  for (TriangulationKernel k : {TriangulationKernel::kGeneric, TriangulationKernel::kAvx2}) {
    auto t = table(rig, k);
    ASSERT_TRUE(t);
    cv::Mat points;
    ASSERT_TRUE(t->triangulate(m.col, m.row, TriangulationAxis::kBoth, points));
    double worst = 0;
    int compared = 0;
    for (int y = 0; y < points.rows; ++y)
      for (int x = 0; x < points.cols; x += x + 8 >= points.cols ? 1 : 7) {
        const float c = m.col.at<float>(y, x), r = m.row.at<float>(y, x);
        const auto ref = tri.rayRay({double(x), double(y)}, {c, r});
        const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
        if (!ref || !std::isfinite(p[2])) continue;
        worst = std::max(worst, cv::norm(cv::Vec3d(p[0], p[1], p[2]) - ref->X));
        ++compared;
      }
    std::printf("%s kernel: %d points, worst error against exact %.5f mm\n",
                triangulationKernelName(k), compared, worst);
    EXPECT_GT(compared, 50000);
    EXPECT_LT(worst, 0.01);
  }
}

TEST(TriangulationKernel, AutoPicksAvx2WhereAvailableAndTheVariableOverrides) {
  const ProCamRig rig = test::syntheticRig();
  const char* was = std::getenv("PROCAM_TRIANGULATION_KERNEL");
  const std::string saved = was ? was : "";
  ::unsetenv("PROCAM_TRIANGULATION_KERNEL");
  auto t = TriangulationTable::build(rig);
  ASSERT_TRUE(t) << t.error();
  EXPECT_EQ(t->kernel(),
            avx2Available() ? TriangulationKernel::kAvx2 : TriangulationKernel::kGeneric);
  ::setenv("PROCAM_TRIANGULATION_KERNEL", "generic", 1);
  t = TriangulationTable::build(rig);
  ASSERT_TRUE(t) << t.error();
  EXPECT_EQ(t->kernel(), TriangulationKernel::kGeneric);
  // An explicit choice is not overridden.
  if (avx2Available()) {
    t = TriangulationTable::build(rig, TriangulationKernel::kAvx2);
    ASSERT_TRUE(t) << t.error();
    EXPECT_EQ(t->kernel(), TriangulationKernel::kAvx2);
  }
  ::setenv("PROCAM_TRIANGULATION_KERNEL", "avx512", 1);
  t = TriangulationTable::build(rig);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().find("PROCAM_TRIANGULATION_KERNEL"), std::string::npos) << t.error();
  EXPECT_NE(t.error().find("'avx512'"), std::string::npos) << t.error();
  EXPECT_NE(t.error().find("generic, avx2 or auto"), std::string::npos) << t.error();
  if (!avx2Available()) {
    auto a = TriangulationTable::build(rig, TriangulationKernel::kAvx2);
    ASSERT_FALSE(a);
    EXPECT_NE(a.error().find("avx2"), std::string::npos) << a.error();
  }
  if (was)
    ::setenv("PROCAM_TRIANGULATION_KERNEL", saved.c_str(), 1);
  else
    ::unsetenv("PROCAM_TRIANGULATION_KERNEL");
}

}  // namespace
}  // namespace procam::vision
