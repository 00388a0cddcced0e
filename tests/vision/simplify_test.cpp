// Simplification of organised depth (vision/simplify): the deviation bound at every input point,
// elimination on planar walls, features kept, discontinuities left open, bad input refused.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "tests/vision/model_scene.hpp"
#include "vision/obj_io.hpp"
#include "vision/ply_io.hpp"
#include "vision/simplify.hpp"
#include "vision/simplify_deviation.hpp"

namespace pv = procam::vision;
using procam::test::lookAt;

namespace {

// Distance of p to the mesh, through a 3D grid of triangle bounding boxes: independent of the
// image-grid coverage that the simplifier itself uses.
class MeshDistance {
 public:
  MeshDistance(const pv::TriangleMesh& m, double cell) : m_(m), cell_(cell) {
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      cv::Vec3f lo = m.vertices[std::size_t(m.faces[f][0])], hi = lo;
      for (int k = 1; k < 3; ++k) {
        const cv::Vec3f& v = m.vertices[std::size_t(m.faces[f][k])];
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
      }
      const auto a = key(lo - cv::Vec3f::all(float(cell))),
                 b = key(hi + cv::Vec3f::all(float(cell)));
      for (int x = a[0]; x <= b[0]; ++x)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int z = a[2]; z <= b[2]; ++z) grid_[{x, y, z}].push_back(f);
    }
  }
  double operator()(const cv::Vec3f& p) const {
    auto it = grid_.find(key(p));
    double best = 1e300;
    if (it == grid_.end()) return best;
    for (std::size_t f : it->second) {
      const auto& F = m_.faces[f];
      best = std::min(
          best, pv::pointTriangleDistance(cv::Vec3d(p), cv::Vec3d(m_.vertices[std::size_t(F[0])]),
                                          cv::Vec3d(m_.vertices[std::size_t(F[1])]),
                                          cv::Vec3d(m_.vertices[std::size_t(F[2])])));
    }
    return best;
  }

 private:
  std::array<int, 3> key(const cv::Vec3f& p) const {
    return {int(std::floor(p[0] / cell_)), int(std::floor(p[1] / cell_)),
            int(std::floor(p[2] / cell_))};
  }
  const pv::TriangleMesh& m_;
  double cell_;
  std::map<std::array<int, 3>, std::vector<std::size_t>> grid_;
};

cv::Mat officeMap(double sigma, cv::Mat* labels = nullptr) {
  const auto cam = procam::test::testCamera(320, 240, 260);
  return procam::test::renderPointMap(procam::test::officeScene(), cam,
                                      lookAt({0, -300, 0}, {0, 250, 2200}), sigma, 7, labels);
}

}  // namespace

TEST(PointTriangleDistance, MatchesDenseSampling) {
  const cv::Vec3d a(0, 0, 0), b(10, 0, 0), c(0, 8, 2);
  cv::RNG rng(3);
  for (int i = 0; i < 200; ++i) {
    const cv::Vec3d p(rng.uniform(-5.0, 15.0), rng.uniform(-5.0, 12.0), rng.uniform(-4.0, 6.0));
    double best = 1e300;
    for (int u = 0; u <= 200; ++u)
      for (int v = 0; u + v <= 200; ++v)
        best = std::min(best, cv::norm(p - (a + (b - a) * (u / 200.0) + (c - a) * (v / 200.0))));
    EXPECT_NEAR(pv::pointTriangleDistance(p, a, b, c), best, 0.06) << p;
    EXPECT_LE(pv::pointTriangleDistance(p, a, b, c), best + 1e-9);
  }
}

// Points of a map more than eps off the mesh over them (measureDeviation, as the benchmark
// counts them).
std::size_t pointsOverEpsilon(const pv::DeviationReport& d, double eps) {
  std::size_t n = 0;
  for (int y = 0; y < d.per_pixel.rows; ++y)
    for (int x = 0; x < d.per_pixel.cols; ++x) n += d.per_pixel.at<float>(y, x) > eps;
  return n;
}

// docs/surface_model.md's figures for procam's simplifier, eps 1 mm, on vision_simplify_bench's
// maps: the wall 160 triangles, max 0.60 mm; the office 13,608 triangles, max 0.98 mm, no point
// over eps. Held at 1.5x (triangles and deviation; the office's deviation at eps itself, the
// guarantee, which is tighter) and the office's points over eps at 0.
TEST(Simplify, PlanarWallEliminatesAtLeastNinetyPercent) {
  // 640x480 camera 2.5 m from a wall, 0.1 mm depth noise, seen obliquely (20 degrees).
  const cv::Mat& P = procam::test::figureWallMap();
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 1.0});
  ASSERT_TRUE(r) << r.error();
  EXPECT_GE(r->stats.elimination, 0.90);
  EXPECT_LE(r->stats.max_deviation_mm, 1.0);
  EXPECT_EQ(r->stats.uncovered, 0u);
  EXPECT_EQ(r->stats.points_in, std::size_t(640 * 480));
  const pv::DeviationReport d = pv::measureDeviation(P, r->mesh);
  EXPECT_LE(r->mesh.faces.size(), 240u) << "published 160 triangles";
  EXPECT_LE(d.max_mm, 0.90) << "published 0.60 mm";
  RecordProperty("elimination", std::to_string(r->stats.elimination));
  std::printf(
      "wall: %zu points -> %zu vertices, %zu triangles (%.2f%% eliminated, %.3f%% fewer "
      "triangles), max %.3f mm, rms %.3f mm, %d rounds\n",
      r->stats.points_in, r->stats.vertices_out, r->stats.triangles_out, 100 * r->stats.elimination,
      100.0 * (1.0 - double(r->mesh.faces.size()) / double(pv::organisedMesh(P).faces.size())),
      d.max_mm, r->stats.rms_deviation_mm, r->stats.rounds);
}

TEST(Simplify, TheOfficeFigureIsHeld) {
  const cv::Mat& P = procam::test::figureOfficeMap();
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 1.0});
  ASSERT_TRUE(r) << r.error();
  const pv::DeviationReport d = pv::measureDeviation(P, r->mesh);
  const std::size_t full = pv::organisedMesh(P).faces.size();
  std::printf("office 640x480: %zu -> %zu triangles (%.2f%% fewer), max %.3f mm, %zu over eps\n",
              full, r->mesh.faces.size(),
              100.0 * (1.0 - double(r->mesh.faces.size()) / double(full)), d.max_mm,
              pointsOverEpsilon(d, 1.0));
  EXPECT_LE(r->mesh.faces.size(), 20412u) << "published 13,608 triangles";
  EXPECT_LE(d.max_mm, 1.0) << "published 0.98 mm, bounded by eps";
  EXPECT_EQ(pointsOverEpsilon(d, 1.0), 0u);
}

TEST(Simplify, DeviationBoundHoldsAtEveryInputPoint) {
  const cv::Mat P = officeMap(0.1);
  for (double eps : {1.0, 3.0}) {
    auto r = pv::simplifyPointMap(P, {.epsilon_mm = eps});
    ASSERT_TRUE(r) << r.error();
    // Every point on a surface (covered by the full-resolution mesh) is within epsilon of the
    // simplified mesh, measured in 3D independently of the simplifier's bookkeeping.
    const pv::TriangleMesh full = pv::organisedMesh(P);
    const pv::DeviationReport fullCover = pv::measureDeviation(P, full);
    const MeshDistance dist(r->mesh, 10.0);
    std::size_t checked = 0;
    double worst = 0;
    for (int y = 0; y < P.rows; ++y)
      for (int x = 0; x < P.cols; ++x) {
        if (!std::isfinite(fullCover.per_pixel.at<float>(y, x))) continue;
        worst = std::max(worst, dist(P.at<cv::Vec3f>(y, x)));
        ++checked;
      }
    EXPECT_LE(worst, eps) << "epsilon " << eps;
    EXPECT_GT(checked, std::size_t(0.9 * P.total()));
    // Simplification opens no holes: it covers every pixel the full-resolution mesh covers.
    EXPECT_GE(r->stats.points_in - r->stats.uncovered, fullCover.covered);
    EXPECT_GT(r->stats.elimination, 0.5) << "epsilon " << eps;
    std::printf("office eps %.1f: %zu -> %zu vertices (%.1f%%), %zu triangles, max %.3f mm\n", eps,
                r->stats.points_in, r->stats.vertices_out, 100 * r->stats.elimination,
                r->stats.triangles_out, worst);
  }
}

TEST(Simplify, NoTriangleBridgesADepthDiscontinuity) {
  cv::Mat labels;
  const cv::Mat P = officeMap(0.0, &labels);
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 2.0});
  ASSERT_TRUE(r) << r.error();
  // Surfaces that stand in front of the wall (0) with a step: the box (6..11) and the sphere
  // (1000) everywhere, the leaning board (2..5) where its foot stands out by more than 50 mm
  // (near its top it touches the wall, and its top edge joins the two for real).
  auto separate = [](int a, int b, double step_mm) {
    auto sep = [&](int p, int q) {
      return p == 0 && ((q >= 6 && q <= 11) || q == 1000 || (q >= 2 && q <= 5 && step_mm > 50));
    };
    return sep(a, b) || sep(b, a);
  };
  int bridges = 0, edges = 0;
  for (const auto& f : r->mesh.faces)
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) {
        const int pi = r->mesh.pixel[std::size_t(f[i])], pj = r->mesh.pixel[std::size_t(f[j])];
        const double step = std::abs(cv::norm(r->mesh.vertices[std::size_t(f[i])]) -
                                     cv::norm(r->mesh.vertices[std::size_t(f[j])]));
        const int li = labels.at<int>(pi / P.cols, pi % P.cols),
                  lj = labels.at<int>(pj / P.cols, pj % P.cols);
        if (separate(li, lj, step)) ++bridges;
        edges += li != lj;
      }
  EXPECT_EQ(bridges, 0);
  EXPECT_GT(edges, 0) << "surfaces that do touch (desk and wall) stay joined";
}

TEST(Simplify, CurvaturePassKeepsEdges) {
  const cv::Mat P = officeMap(0.0);
  pv::SimplifyOptions o;
  o.epsilon_mm = 5.0;  // loose, so only the curvature pass keeps the creases
  auto r = pv::simplifyPointMap(P, o);
  ASSERT_TRUE(r) << r.error();
  EXPECT_GT(r->stats.feature_points, 100u);
  const pv::LocalPlanes planes = pv::fitLocalPlanes(P);
  cv::Mat vertex(P.size(), CV_8U, cv::Scalar(0));
  for (auto id : r->mesh.pixel) vertex.at<uchar>(id / P.cols, id % P.cols) = 1;
  int far = 0;
  for (int y = 0; y < P.rows; ++y)
    for (int x = 0; x < P.cols; ++x) {
      const float c = planes.curvature.at<float>(y, x);
      if (!(c > o.curvature_threshold)) continue;
      bool near = false;
      for (int v = std::max(0, y - 2); v <= std::min(P.rows - 1, y + 2) && !near; ++v)
        for (int u = std::max(0, x - 2); u <= std::min(P.cols - 1, x + 2); ++u)
          if (vertex.at<uchar>(v, u)) near = true;
      far += !near;
    }
  EXPECT_EQ(far, 0) << "feature pixels without a vertex within 2 pixels";
}

TEST(Simplify, SphereWithinBound) {
  procam::test::Scene s;
  s.spheres.push_back({{0, 0, 1500}, 300});
  const auto cam = procam::test::testCamera(240, 240, 300);
  const cv::Mat P = procam::test::renderPointMap(s, cam, pv::Pose{}, 0.05, 5);
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 1.0});
  ASSERT_TRUE(r) << r.error();
  EXPECT_LE(r->stats.max_deviation_mm, 1.0);
  EXPECT_GT(r->stats.elimination, 0.8);
  // Up to about 75 degrees of incidence the sphere is one surface; only its rim is left out,
  // and no less of it than the full-resolution mesh covers.
  const pv::DeviationReport full = pv::measureDeviation(P, pv::organisedMesh(P));
  EXPECT_GE(r->stats.points_in - r->stats.uncovered, full.covered);
  EXPECT_LT(double(r->stats.uncovered), 0.05 * double(r->stats.points_in));
}

TEST(Simplify, RefusesBadInput) {
  EXPECT_FALSE(pv::simplifyPointMap(cv::Mat()));
  EXPECT_FALSE(pv::simplifyPointMap(cv::Mat(10, 10, CV_32F, cv::Scalar(1))));
  const cv::Mat nan(20, 20, CV_32FC3, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  auto r = pv::simplifyPointMap(nan);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("NaN"), std::string::npos) << r.error();
  const cv::Mat P = officeMap(0.0);
  EXPECT_FALSE(pv::simplifyPointMap(P, {.epsilon_mm = 0}));
  EXPECT_FALSE(pv::simplifyPointMap(P, {.epsilon_mm = std::nan("")}));
}

TEST(MeshFiles, PlyAndObjRoundTrip) {
  const cv::Mat P = officeMap(0.0);
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 2.0});
  ASSERT_TRUE(r);
  r->mesh.reflectance.assign(r->mesh.vertices.size(), 0.5f);
  const auto dir =
      std::filesystem::temp_directory_path() / ("procam_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(pv::writeMeshPly(dir / "m.ply", r->mesh));
  auto back = pv::readPly(dir / "m.ply");
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->cloud.points.size(), r->mesh.vertices.size());
  ASSERT_EQ(back->faces.size(), r->mesh.faces.size());
  EXPECT_EQ(back->cloud.points[5], r->mesh.vertices[5]);
  EXPECT_EQ(back->faces.back(), r->mesh.faces.back());
  EXPECT_FLOAT_EQ(back->cloud.reflectance[3], 0.5f);
  ASSERT_TRUE(pv::writeMeshObj(dir / "m.obj", r->mesh));
  EXPECT_GT(std::filesystem::file_size(dir / "m.obj"), 0u);
  // Truncated and foreign files are refused with the file named.
  std::filesystem::resize_file(dir / "m.ply", std::filesystem::file_size(dir / "m.ply") - 7);
  auto cut = pv::readPly(dir / "m.ply");
  ASSERT_FALSE(cut);
  EXPECT_NE(cut.error().find("m.ply"), std::string::npos);
  EXPECT_FALSE(pv::readPly(dir / "m.obj"));
  EXPECT_FALSE(pv::readPly(dir / "missing.ply"));
  // Nothing but the outputs is left (no temporaries).
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2);
  std::filesystem::remove_all(dir);
}

TEST(Simplify, BoundHoldsWithRepeatedPoints) {
  // Real maps repeat points (lossy files, saturated decoding): degenerate triangles must not
  // slip through the check.
  cv::Mat P = officeMap(0.2);
  for (int y = 0; y < P.rows; ++y)
    for (int x = 0; x + 1 < P.cols; x += 3) P.at<cv::Vec3f>(y, x + 1) = P.at<cv::Vec3f>(y, x);
  auto r = pv::simplifyPointMap(P, {.epsilon_mm = 1.0});
  ASSERT_TRUE(r) << r.error();
  EXPECT_LE(r->stats.max_deviation_mm, 1.0);
  EXPECT_LT(r->stats.uncovered, r->stats.points_in / 20);
}
