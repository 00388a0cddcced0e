// `procam decode`'s time on a shared sample pose (capture_0: 42 PNGs, 1280x1024 8-bit grey), in
// one run so the shares are comparable (label bench):
//   BM_ReadPoseOneThread   readCaptures on one thread (what `procam decode` did before)
//   BM_ReadPoseParallel    readCaptures on every core (what it does now)
//   BM_ReadPoseSpng        the 42 files decoded by libspng on one thread (the candidate decoder,
//                          against OpenCV's imdecode, which uses libpng; only where the build
//                          found libspng)
//   BM_DecodePose          procam decode() of the read pose
//   BM_OpenCvGetProjPixel  OpenCV contrib GrayCodePattern::getProjPixel over every pixel
// Reading is timed in wall time (UseRealTime): the parallel read's work is on other threads, which
// the calling thread's CPU time does not see. Without the shared datasets the benchmarks report
// an error and time nothing.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <optional>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/structured_light.hpp>

#if PROCAM_BENCH_SPNG
#include <spng.h>
#endif

#include "tests/support/test_paths.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procam::vision;

struct Pose {
  std::vector<fs::path> files;
  std::vector<cv::Mat> captures;
  // The sample's pattern code (1024x768 pattern pixels, 10 + 10 bits), as decode_sample_test.
  CodeSpec spec = *CodeSpec::make({.proj_width = 1024, .proj_height = 768});
  std::vector<FrameTag> frames = *parseLayout("opencv", spec);
};

const std::optional<Pose>& pose() {
  static const std::optional<Pose> p = []() -> std::optional<Pose> {
    const auto shared = procam::test::sharedDir();
    if (!shared) return std::nullopt;
    auto files = listImages(*shared / "datasets/procam-calibration-sample/capture_0");
    if (!files || files->size() != 42) return std::nullopt;
    auto captures = readCaptures(*files, {}, 1);
    if (!captures) return std::nullopt;
    Pose out;
    out.files = *files;
    out.captures = *captures;
    return out;
  }();
  return p;
}

bool havePose(benchmark::State& state) {
  if (pose()) return true;
  state.SkipWithError("shared sample not found (PROCAM_SHARED or ../shared)");
  return false;
}

void readBench(benchmark::State& state, unsigned threads) {
  if (!havePose(state)) return;
  for (auto _ : state) {
    auto r = readCaptures(pose()->files, {}, threads);
    if (!r) state.SkipWithError(r.error().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.counters["threads"] =
      threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
}

void BM_ReadPoseOneThread(benchmark::State& state) {
  readBench(state, 1);
}
BENCHMARK(BM_ReadPoseOneThread)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

void BM_ReadPoseParallel(benchmark::State& state) {
  readBench(state, 0);
}
BENCHMARK(BM_ReadPoseParallel)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();

#if PROCAM_BENCH_SPNG
// The file's bytes as readCapture has them (read whole, then decoded), into 8-bit grey.
cv::Mat spngDecode(const std::vector<char>& bytes) {
  spng_ctx* ctx = spng_ctx_new(0);
  spng_set_png_buffer(ctx, bytes.data(), bytes.size());
  spng_ihdr ihdr{};
  cv::Mat out;
  std::size_t size = 0;
  if (spng_get_ihdr(ctx, &ihdr) == 0 && spng_decoded_image_size(ctx, SPNG_FMT_G8, &size) == 0) {
    out.create(static_cast<int>(ihdr.height), static_cast<int>(ihdr.width), CV_8U);
    if (size != out.total() || spng_decode_image(ctx, out.data, size, SPNG_FMT_G8, 0) != 0)
      out.release();
  }
  spng_ctx_free(ctx);
  return out;
}

void BM_ReadPoseSpng(benchmark::State& state) {
  if (!havePose(state)) return;
  for (auto _ : state) {
    for (std::size_t i = 0; i < pose()->files.size(); ++i) {
      std::ifstream in(pose()->files[i], std::ios::binary);
      const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
      const cv::Mat img = spngDecode(bytes);
      // Same pixels as OpenCV's decoder, or the comparison means nothing.
      if (img.empty() || cv::norm(img, pose()->captures[i], cv::NORM_INF) != 0)
        state.SkipWithError("libspng decoded a different image");
      benchmark::DoNotOptimize(img.data);
    }
  }
}
BENCHMARK(BM_ReadPoseSpng)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime();
#endif

void BM_DecodePose(benchmark::State& state) {
  if (!havePose(state)) return;
  cv::setNumThreads(1);
  DecodeOptions options;
  DecodeResult out;
  for (auto _ : state) {
    auto r = decode(pose()->spec, pose()->frames, pose()->captures, options, out);
    if (!r) state.SkipWithError(r.error().c_str());
    benchmark::DoNotOptimize(out.col.data);
  }
}
BENCHMARK(BM_DecodePose)->Unit(benchmark::kMillisecond)->Repetitions(5);

void BM_OpenCvGetProjPixel(benchmark::State& state) {
  if (!havePose(state)) return;
  cv::setNumThreads(1);
  cv::structured_light::GrayCodePattern::Params params;
  params.width = 1024;
  params.height = 768;
  auto peer = cv::structured_light::GrayCodePattern::create(params);
  const std::vector<cv::Mat> patterns(pose()->captures.begin(), pose()->captures.begin() + 40);
  for (auto _ : state) {
    long decoded = 0;
    cv::Point p;
    for (int y = 0; y < 1024; ++y)
      for (int x = 0; x < 1280; ++x) decoded += !peer->getProjPixel(patterns, x, y, p);
    benchmark::DoNotOptimize(decoded);
  }
}
BENCHMARK(BM_OpenCvGetProjPixel)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

}  // namespace
