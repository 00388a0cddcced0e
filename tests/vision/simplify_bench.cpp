// Simplification against meshoptimizer (Kapoulkine; quadric edge collapse) on the same full-
// resolution mesh at the same error: reduction, time, and the deviation each really achieves,
// measured the same way (every input point against the triangle over it). Medians of 5.
#include <benchmark/benchmark.h>

#include "tests/vision/meshopt_reference.hpp"
#include "tests/vision/model_scene.hpp"
#include "vision/simplify.hpp"
#include "vision/simplify_deviation.hpp"

namespace pv = procam::vision;

namespace {

constexpr double kEpsilon = 1.0;

const cv::Mat& scene(int which) {
  return which == 0 ? procam::test::figureWallMap() : procam::test::figureOfficeMap();
}
const char* sceneName(int which) {
  return which == 0 ? "wall" : "office";
}

void report(benchmark::State& state, const cv::Mat& P, const pv::TriangleMesh& m,
            std::size_t tris_in) {
  const pv::DeviationReport d = pv::measureDeviation(P, m);
  state.counters["triangles"] = double(m.faces.size());
  state.counters["reduction_pct"] = 100.0 * (1.0 - double(m.faces.size()) / double(tris_in));
  state.counters["max_dev_mm"] = d.max_mm;
  state.counters["rms_dev_mm"] = d.rms_mm;
  state.counters["over_eps_pts"] = [&] {
    double n = 0;
    for (int y = 0; y < d.per_pixel.rows; ++y)
      for (int x = 0; x < d.per_pixel.cols; ++x) n += d.per_pixel.at<float>(y, x) > kEpsilon;
    return n;
  }();
  state.SetLabel(sceneName(int(state.range(0))));
}

void BM_ProcamSimplify(benchmark::State& state) {
  const cv::Mat& P = scene(int(state.range(0)));
  const std::size_t tris_in = pv::organisedMesh(P).faces.size();
  pv::TriangleMesh out;
  for (auto _ : state) {
    auto r = pv::simplifyPointMap(P, {.epsilon_mm = kEpsilon});
    if (!r) state.SkipWithError(r.error().c_str());
    out = std::move(r->mesh);
  }
  report(state, P, out, tris_in);
}

void BM_Meshoptimizer(benchmark::State& state) {
  const cv::Mat& P = scene(int(state.range(0)));
  const pv::TriangleMesh full = pv::organisedMesh(P);
  procam::test::MeshoptimizerReference meshopt(full);
  for (auto _ : state) benchmark::DoNotOptimize(meshopt.simplify(kEpsilon));
  report(state, P, meshopt.result(), full.faces.size());
}

}  // namespace

BENCHMARK(BM_ProcamSimplify)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Meshoptimizer)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
