// Registration: point-to-plane ICP (ours) against plain point-to-point ICP (Besl & McKay) from
// the same start, 2 cm and 2 degrees off: time and final error. Medians of 5.
#include <benchmark/benchmark.h>

#include <cmath>

#include "tests/vision/model_scene.hpp"
#include "vision/registration.hpp"

namespace pv = procam::vision;
using procam::test::lookAt;

namespace {

struct Data {
  pv::PointCloud a, b;
  pv::Pose truth, start;
};

const Data& data() {
  static const Data d = [] {
    Data x;
    const auto cam = procam::test::testCamera(320, 240, 400);
    const pv::Pose w2a = lookAt({-350, -300, 0}, {-600, 250, 2300});
    const pv::Pose w2b = lookAt({350, -280, 40}, {600, 250, 2300});
    x.a = pv::cloudFromPointMap(
        procam::test::renderPointMap(procam::test::officeScene(), cam, w2a, 0.2, 1));
    x.b = pv::cloudFromPointMap(
        procam::test::renderPointMap(procam::test::officeScene(), cam, w2b, 0.2, 2));
    pv::estimateNormals(x.b);
    x.truth = w2a.inverse().then(w2b);
    x.start = x.truth.then(
        pv::Pose::fromRodrigues(cv::normalize(cv::Vec3d(0.3, -0.8, 0.5)) * (2.0 * CV_PI / 180),
                                cv::normalize(cv::Vec3d(1, 0.5, -0.7)) * 20.0));
    return x;
  }();
  return d;
}

void run(benchmark::State& state, pv::IcpMetric metric) {
  const Data& d = data();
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
