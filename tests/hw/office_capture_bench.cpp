// One 640x480 capture of the 1998 office on one core: the steady case (nothing moved since the
// last capture: only the word look-ups and the sensor), the walking person (the cache redoes the
// pixels the person can touch, once a motion step), and the noise-free signal alone.
#include <benchmark/benchmark.h>

#include "tests/hw/office_fixtures.hpp"

namespace procam::hw::sim {
namespace {

struct Office {
  std::unique_ptr<OfficeWorld> world = test::makeWorld(test::officeInstallation());
  LightTransport light{*world};
  Office() {
    for (int j = 0; j < world->projectorCount(); ++j) {
      // Half the mirrors on in every slot: a stripe pattern, so word look-ups are not uniform.
      cv::Mat f(world->projector(j).model.size, CV_32SC1);
      for (int y = 0; y < f.rows; ++y)
        for (int x = 0; x < f.cols; ++x) f.at<int>(y, x) = ((x / 8) % 2) ? 0x00AAAAAA : 0x00555555;
      (void)light.show(j, 0, f);
    }
  }
  Exposure at(std::int64_t frame, int slot) const {
    return {0, world->clock().slotStart(frame, slot) + sched::Nanos(50'000), sched::Nanos(500'000)};
  }
};

void BM_CaptureSteady(benchmark::State& state) {
  Office o;
  (void)o.light.capture(o.at(1, 3));  // builds the cache
  for (auto _ : state) {
    auto img = o.light.capture(o.at(1, 3));
    benchmark::DoNotOptimize(img);
  }
}
BENCHMARK(BM_CaptureSteady)->Unit(benchmark::kMillisecond);

void BM_CaptureWalking(benchmark::State& state) {
  Office o;
  (void)o.light.capture(o.at(1, 3));
  std::int64_t frame = 2;
  std::size_t redone = 0;
  for (auto _ : state) {
    auto img = o.light.capture(o.at(frame++, 3));  // a new frame: the person has moved
    redone += o.light.lastRecomputed(0);
    benchmark::DoNotOptimize(img);
  }
  state.counters["pixels_redone"] =
      benchmark::Counter(static_cast<double>(redone), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_CaptureWalking)->Unit(benchmark::kMillisecond);

void BM_CacheBuild(benchmark::State& state) {
  for (auto _ : state) {
    Office o;
    auto img = o.light.signal(o.at(1, 3));
    benchmark::DoNotOptimize(img);
  }
}
BENCHMARK(BM_CacheBuild)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace procam::hw::sim
