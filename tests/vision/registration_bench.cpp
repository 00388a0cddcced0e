// Registration: point-to-plane ICP (ours) against plain point-to-point ICP (Besl & McKay) from
// the same start, 2 cm and 2 degrees off: time and final error. Medians of 5.
#include <benchmark/benchmark.h>

#include <cmath>

#include "tests/vision/model_scene.hpp"
#include "vision/registration.hpp"

namespace pv = procam::vision;

namespace {

void run(benchmark::State& state, pv::IcpMetric metric) {
  const auto& d = procam::test::figureRegistrationCase();
  pv::RegistrationOptions o;
  o.icp.metric = metric;
  o.icp.max_iterations = 100;
  pv::Registration r;
  for (auto _ : state) {
    auto res = pv::registerClouds(d.a, d.b, d.start, o);
    if (!res) {
      state.SkipWithError(res.error().c_str());
      return;
    }
    r = *res;
  }
  double s2 = 0;
  for (const auto& p : d.a.points)
    s2 += std::pow(cv::norm(r.a_to_b.apply(cv::Vec3d(p)) - d.truth.apply(cv::Vec3d(p))), 2);
  state.counters["error_mm"] = std::sqrt(s2 / double(d.a.points.size()));
  state.counters["rms_mm"] = r.icp.rms_mm;
  state.counters["iterations"] = r.icp.iterations;
  state.counters["converged"] = r.icp.converged;
}

void BM_IcpPointToPlane(benchmark::State& s) {
  run(s, pv::IcpMetric::kPointToPlane);
}
void BM_IcpPointToPoint(benchmark::State& s) {
  run(s, pv::IcpMetric::kPointToPoint);
}

}  // namespace

BENCHMARK(BM_IcpPointToPlane)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_IcpPointToPoint)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
