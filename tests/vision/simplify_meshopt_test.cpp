// docs/surface_model.md's figures for meshoptimizer 0.18, the comparison the page draws with
// procam's simplifier (vision_simplify_test holds procam's own): the same call as
// vision_simplify_bench, eps 1 mm. Wall: 6,916 triangles, max 0.60 mm. Office: 9,078 triangles,
// max 1.92 mm, 183 points over eps (its error is a quadric estimate, not a bound). Agreement
// figures of a third party's deterministic output: held within 1 % (counts) and 0.01 mm (the
// page's resolution).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/vision/meshopt_reference.hpp"
#include "tests/vision/model_scene.hpp"
#include "vision/simplify.hpp"
#include "vision/simplify_deviation.hpp"

namespace pv = procam::vision;

namespace {

struct Measured {
  std::size_t triangles = 0, over_eps = 0;
  double max_mm = 0;
};

Measured measure(const cv::Mat& P) {
  const pv::TriangleMesh full = pv::organisedMesh(P);
  procam::test::MeshoptimizerReference meshopt(full);
  meshopt.simplify(1.0);
  const pv::TriangleMesh out = meshopt.result();
  const pv::DeviationReport d = pv::measureDeviation(P, out);
  Measured m{out.faces.size(), 0, d.max_mm};
  for (int y = 0; y < d.per_pixel.rows; ++y)
    for (int x = 0; x < d.per_pixel.cols; ++x) m.over_eps += d.per_pixel.at<float>(y, x) > 1.0f;
  std::printf("meshoptimizer: %zu -> %zu triangles (%.2f%% fewer), max %.3f mm, %zu over eps\n",
              full.faces.size(), m.triangles,
              100.0 * (1.0 - double(m.triangles) / double(full.faces.size())), m.max_mm,
              m.over_eps);
  return m;
}

}  // namespace

TEST(MeshoptimizerComparison, Wall) {
  const Measured m = measure(procam::test::figureWallMap());
  EXPECT_NEAR(double(m.triangles), 6916, 69.16);
  EXPECT_NEAR(m.max_mm, 0.60, 0.01);
  EXPECT_EQ(m.over_eps, 0u);
}

TEST(MeshoptimizerComparison, OfficeExceedsEpsilon) {
  const Measured m = measure(procam::test::figureOfficeMap());
  EXPECT_NEAR(double(m.triangles), 9078, 90.78);
  EXPECT_NEAR(m.max_mm, 1.92, 0.01);
  EXPECT_NEAR(double(m.over_eps), 183, 1.83);
}
