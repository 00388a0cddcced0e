// The render task's work every frame: packing the last drawing's drive images of the default
// unit's five 800x600 projectors with the frame's code planes (packDriveWords, the table path of
// one LED group), over the frames of the plan's cycle. Issue 16's goal: <= 2 ms a frame on one
// core. The byte packer it is tested against (packDriveImage) runs beside it as the peer.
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
      auto words = pack(in.drive[j], fp.projectors[j], frame, in.codes[j]);
      benchmark::DoNotOptimize(words);
    }
    ++frame;
  }
}

void BM_PackWords_5x800x600(benchmark::State& state) {
  packFrames(state, [](const cv::Mat& d, const std::vector<sched::Slot>& s, std::int64_t f,
                       const cv::Mat& c) { return packDriveWords(d, s, f, c); });
}

void BM_PackBytes_5x800x600(benchmark::State& state) {
  packFrames(state, [](const cv::Mat& d, const std::vector<sched::Slot>& s, std::int64_t f,
                       const cv::Mat& c) { return packDriveImage(d, s, f, c); });
}

BENCHMARK(BM_PackWords_5x800x600)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PackBytes_5x800x600)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace procam::unit
