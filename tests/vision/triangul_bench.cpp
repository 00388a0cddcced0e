// Benchmarks (label bench): table triangulation of a 1280x1024 organised map on one thread,
// against cv::triangulatePoints on the same correspondences; sparse update of 1% against full.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include "tests/vision/calib_synthetic.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {
namespace {

struct Fixture {
  ProCamRig rig;
  std::optional<TriangulationTable> table;
  cv::Mat col, row;
  // The same correspondences for OpenCV: undistorted normalised points (undistortion not timed).
  cv::Mat cam_norm, proj_norm;              // 2 x N, CV_64F
  std::vector<std::int32_t> sparse;         // random order
  std::vector<std::int32_t> sparse_sorted;  // the same pixels in image order (a mask scan's order)

  Fixture() {
    cv::setNumThreads(1);
    rig = test::syntheticRig();
    table.emplace(*TriangulationTable::build(rig));
    col = cv::Mat(rig.camera.size, CV_32F, std::numeric_limits<float>::quiet_NaN());
    row = col.clone();
    // A slanted wall 1-2 m away fills the view.
    std::vector<cv::Point2d> cn, pn;
    for (int y = 0; y < col.rows; ++y)
      for (int x = 0; x < col.cols; ++x) {
        const cv::Vec3d r = rig.camera.ray({double(x), double(y)});
        const cv::Vec3d X = (1000.0 + 0.5 * x + 0.3 * y) * r;
        const cv::Vec3d P = rig.cam_to_proj.apply(X);
        const cv::Point2d q = rig.projector.project(P);
        if (q.x >= 0 && q.y >= 0 && q.x <= rig.projector.size.width - 1 &&
            q.y <= rig.projector.size.height - 1) {
          col.at<float>(y, x) = static_cast<float>(q.x);
          row.at<float>(y, x) = static_cast<float>(q.y);
        }
        cn.emplace_back(r[0], r[1]);
        pn.emplace_back(P[0] / P[2], P[1] / P[2]);
      }
    cam_norm = cv::Mat(cn).reshape(1).t();
    proj_norm = cv::Mat(pn).reshape(1).t();
    cv::RNG rng(1);
    for (int i = 0; i < col.rows * col.cols / 100; ++i)
      sparse.push_back(rng.uniform(0, col.rows * col.cols));
    sparse_sorted = sparse;
    std::sort(sparse_sorted.begin(), sparse_sorted.end());
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void tableBench(benchmark::State& state, TriangulationAxis axis) {
  Fixture& f = fixture();
  cv::Mat points;
  for (auto _ : state) {
    auto r = f.table->triangulate(f.col, f.row, axis, points);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(points.data);
  }
  state.SetItemsProcessed(state.iterations() * f.col.total());
}

void BM_TableRayRay(benchmark::State& s) {
  tableBench(s, TriangulationAxis::kBoth);
}
void BM_TableColumns(benchmark::State& s) {
  tableBench(s, TriangulationAxis::kColumns);
}
void BM_TableRows(benchmark::State& s) {
  tableBench(s, TriangulationAxis::kRows);
}

void BM_OpenCvTriangulatePoints(benchmark::State& state) {
  Fixture& f = fixture();
  const cv::Matx34d P1(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
  const auto& R = f.rig.cam_to_proj.R;
  const auto& T = f.rig.cam_to_proj.T;
  const cv::Matx34d P2(R(0, 0), R(0, 1), R(0, 2), T[0], R(1, 0), R(1, 1), R(1, 2), T[1], R(2, 0),
                       R(2, 1), R(2, 2), T[2]);
  cv::Mat X4;
  for (auto _ : state) {
    cv::triangulatePoints(P1, P2, f.cam_norm, f.proj_norm, X4);
    benchmark::DoNotOptimize(X4.data);
  }
  state.SetItemsProcessed(state.iterations() * f.col.total());
}

void sparseBench(benchmark::State& state, const std::vector<std::int32_t>& pixels) {
  Fixture& f = fixture();
  cv::Mat points;
  (void)f.table->triangulate(f.col, f.row, TriangulationAxis::kBoth, points);
  for (auto _ : state) {
    auto r = f.table->update(f.col, f.row, pixels, TriangulationAxis::kBoth, points);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}

void BM_SparseUpdate1Percent(benchmark::State& s) {
  sparseBench(s, fixture().sparse);
}
void BM_SparseUpdate1PercentInImageOrder(benchmark::State& s) {
  sparseBench(s, fixture().sparse_sorted);
}

BENCHMARK(BM_TableRayRay)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();
BENCHMARK(BM_TableColumns)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();
BENCHMARK(BM_TableRows)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();
BENCHMARK(BM_OpenCvTriangulatePoints)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_SparseUpdate1Percent)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_SparseUpdate1PercentInImageOrder)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

}  // namespace
}  // namespace procam::vision
