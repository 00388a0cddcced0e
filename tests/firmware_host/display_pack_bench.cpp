// The render task's work every frame: packing the last drawing's drive images of the default
// unit's five 800x600 projectors with the frame's code planes (packDriveWords, one LED group),
// over the frames of the plan's cycle. Issue 16's goal: <= 2 ms a frame on one core. Each
// kernel runs with fresh output buffers (packDriveWords) and with the frame source's reused ones
// (packDriveWordsInto): /auto is what the job runs (the AVX2 kernel where the CPU has it),
// /portable the table look-ups it replaced. The byte packer they are tested against
// (packDriveImage) runs beside them as the peer.
#include <benchmark/benchmark.h>

#include <random>

#include "firmware_host/display/display_packing.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

struct PackInputs {
  sched::SlotPlan plan;
  std::vector<cv::Mat> drive, codes;
};

const PackInputs& inputs() {
  static const PackInputs in = [] {
    PackInputs p;
    auto office = test::loadOffice();
    if (!office) return p;
    p.plan = office->plan;
    std::mt19937 rng(7);
    for (const auto& d : office->unit.projectors) {
      cv::Mat drive(d.height, d.width, CV_8UC3);
      cv::randu(drive, 0, 256);
      cv::Mat codes(d.height, d.width, CV_32SC1);
      for (int y = 0; y < codes.rows; ++y)
        for (int x = 0; x < codes.cols; ++x)
          codes.at<std::uint32_t>(y, x) = rng() & ((1u << p.plan.code_patterns) - 1u);
      p.drive.push_back(drive);
      p.codes.push_back(codes);
    }
    return p;
  }();
  return in;
}

template <class Pack>
void packFrames(benchmark::State& state, Pack pack) {
  const PackInputs& in = inputs();
  if (in.drive.empty()) {
    state.SkipWithError("the default unit's office did not load");
    return;
  }
  std::int64_t frame = 0;
  for (auto _ : state) {
    const auto& fp = in.plan.frame(frame);
    for (std::size_t j = 0; j < in.drive.size(); ++j) {
      if (!pack(j, fp.projectors[j], frame)) {
        state.SkipWithError("packing failed");
        return;
      }
    }
    ++frame;
  }
}

void BM_PackWords_5x800x600(benchmark::State& state, PackKernel kernel) {
  const PackInputs& in = inputs();
  packFrames(state, [&](std::size_t j, const std::vector<sched::Slot>& s, std::int64_t f) {
    auto words = packDriveWords(in.drive[j], s, f, in.codes[j], kernel);
    benchmark::DoNotOptimize(words);
    return words.has_value();
  });
}

void BM_PackWordsInto_5x800x600(benchmark::State& state, PackKernel kernel) {
  const PackInputs& in = inputs();
  std::vector<cv::Mat> out(in.drive.size());
  packFrames(state, [&](std::size_t j, const std::vector<sched::Slot>& s, std::int64_t f) {
    auto ok = packDriveWordsInto(in.drive[j], s, f, in.codes[j], out[j], kernel);
    benchmark::DoNotOptimize(out[j].data);
    return ok.has_value();
  });
}

void BM_PackBytes_5x800x600(benchmark::State& state) {
  const PackInputs& in = inputs();
  packFrames(state, [&](std::size_t j, const std::vector<sched::Slot>& s, std::int64_t f) {
    auto bytes = packDriveImage(in.drive[j], s, f, in.codes[j]);
    benchmark::DoNotOptimize(bytes);
    return bytes.has_value();
  });
}

BENCHMARK_CAPTURE(BM_PackWords_5x800x600, auto, PackKernel::kAuto) -> Unit(benchmark::kMillisecond)
    -> MinTime(2.0);
BENCHMARK_CAPTURE(BM_PackWords_5x800x600, portable, PackKernel::kPortable)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_PackWordsInto_5x800x600, auto, PackKernel::kAuto)
    -> Unit(benchmark::kMillisecond) -> MinTime(2.0);
BENCHMARK_CAPTURE(BM_PackWordsInto_5x800x600, portable, PackKernel::kPortable)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_PackBytes_5x800x600)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace procam::unit
