// Decoding speed on in-memory 1280x1024 8-bit captures of a 10 + 10 bit Gray code with
// complements plus white and black (42 frames), one thread. Compare in one run:
//   BM_ReadOnce          reading every byte of the 42 frames once (the memory floor)
//   BM_BatchDecode       procam decode() of the set
//   BM_OpenCvGetProjPixel  OpenCV contrib GrayCodePattern::getProjPixel looped over all pixels
//   BM_StreamingSet      the streaming decoder fed one capture at a time (time per capture)
//   BM_BatchDecodePageAligned  the same set with every capture at the same offset in its pages,
//                        as separately allocated images are (the worst case for cache sets)
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light.hpp>

#include "vision/decoder.hpp"

namespace {

using namespace procam::vision;

struct Set {
  CodeSpec spec = *CodeSpec::make({.proj_width = 1024, .proj_height = 768});
  std::vector<FrameTag> frames = *parseLayout("opencv", spec);
  std::vector<cv::Mat> captures;
  Set() {
    cv::setNumThreads(1);
    // The projected patterns seen slightly magnified, blurred and noisy, like real captures.
    cv::RNG rng(5);
    for (const cv::Mat& p : renderSequence(spec, frames)) {
      cv::Mat c, f;
      cv::resize(p, c, {1280, 1024}, 0, 0, cv::INTER_LINEAR);
      c.convertTo(f, CV_32F, 0.7, 20);
      cv::GaussianBlur(f, f, {0, 0}, 0.8);
      cv::Mat noise(f.size(), CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0, 2);
      f += noise;
      f.convertTo(c, CV_8U);
      captures.push_back(c);
    }
    // The same bytes, each capture starting on a page boundary of one block.
    const std::size_t pitch = (1280 * 1024 + 4095) / 4096 * 4096;
    block.assign(pitch * captures.size() + 4096, 0);
    auto* base = reinterpret_cast<std::uint8_t*>(
        (reinterpret_cast<std::uintptr_t>(block.data()) + 4095) / 4096 * 4096);
    for (std::size_t i = 0; i < captures.size(); ++i) {
      cv::Mat m(1024, 1280, CV_8U, base + i * pitch);
      captures[i].copyTo(m);
      page_aligned.push_back(m);
    }
  }
  std::vector<std::uint8_t> block;
  std::vector<cv::Mat> page_aligned;
};

const Set& set() {
  static const Set s;
  return s;
}

void BM_ReadOnce(benchmark::State& state) {
  const Set& s = set();
  for (auto _ : state) {
    std::uint64_t total = 0;
    for (const cv::Mat& c : s.captures) {
      const std::uint8_t* p = c.ptr<std::uint8_t>();
      const std::size_t n = c.total();
      std::uint64_t sum = 0;
      // Sums of bytes in 32-bit lanes: vectorised, one pass, no stores.
      std::uint32_t lanes[16] = {};
      for (std::size_t i = 0; i + 16 <= n; i += 16)
        for (int k = 0; k < 16; ++k) lanes[k] += p[i + static_cast<std::size_t>(k)];
      for (std::uint32_t l : lanes) sum += l;
      total += sum;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 42 * 1280 * 1024);
}
BENCHMARK(BM_ReadOnce)->Unit(benchmark::kMillisecond);

void BM_BatchDecode(benchmark::State& state) {
  const Set& s = set();
  DecodeOptions options;
  for (auto _ : state) {
    auto r = decode(s.spec, s.frames, s.captures, options);
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 42 * 1280 * 1024);
}
BENCHMARK(BM_BatchDecode)->Unit(benchmark::kMillisecond);

// Repeated sets into the same result (no allocation, no page faults for the outputs).
void BM_BatchDecodeReuse(benchmark::State& state) {
  const Set& s = set();
  DecodeOptions options;
  DecodeResult out;
  for (auto _ : state) {
    auto ok = decode(s.spec, s.frames, s.captures, options, out);
    benchmark::DoNotOptimize(ok);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 42 * 1280 * 1024);
}
BENCHMARK(BM_BatchDecodeReuse)->Unit(benchmark::kMillisecond);

void BM_BatchDecodePageAligned(benchmark::State& state) {
  const Set& s = set();
  DecodeOptions options;
  DecodeResult out;
  for (auto _ : state) {
    auto ok = decode(s.spec, s.frames, s.page_aligned, options, out);
    benchmark::DoNotOptimize(ok);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 42 * 1280 * 1024);
}
BENCHMARK(BM_BatchDecodePageAligned)->Unit(benchmark::kMillisecond);

void BM_BatchDecodeSubpixel(benchmark::State& state) {
  const Set& s = set();
  DecodeOptions options;
  options.subpixel = true;
  for (auto _ : state) {
    auto r = decode(s.spec, s.frames, s.captures, options);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BatchDecodeSubpixel)->Unit(benchmark::kMillisecond);

void BM_OpenCvGetProjPixel(benchmark::State& state) {
  const Set& s = set();
  cv::structured_light::GrayCodePattern::Params params;
  params.width = 1024;
  params.height = 768;
  auto peer = cv::structured_light::GrayCodePattern::create(params);
  const std::vector<cv::Mat> patterns(s.captures.begin(), s.captures.begin() + 40);
  for (auto _ : state) {
    cv::Mat col(1024, 1280, CV_32F), row(1024, 1280, CV_32F);
    for (int y = 0; y < 1024; ++y)
      for (int x = 0; x < 1280; ++x) {
        cv::Point p;
        const bool error = peer->getProjPixel(patterns, x, y, p);
        col.at<float>(y, x) = error ? -1.0f : static_cast<float>(p.x);
        row.at<float>(y, x) = error ? -1.0f : static_cast<float>(p.y);
      }
    benchmark::DoNotOptimize(col.data);
    benchmark::DoNotOptimize(row.data);
  }
}
BENCHMARK(BM_OpenCvGetProjPixel)->Unit(benchmark::kMillisecond)->Iterations(2);

// One set through the streaming decoder, captures in layout order (each pattern then its
// complement, as a camera delivers them). per_capture is the mean update time of one capture;
// finish() is measured separately.
void BM_StreamingSet(benchmark::State& state) {
  const Set& s = set();
  auto dec = *StreamingDecoder::create(s.spec, s.frames, {1280, 1024}, CV_8U, {});
  DecodeResult out;
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      auto ok = dec.add(i, s.captures[i]);
      benchmark::DoNotOptimize(ok);
    }
    state.PauseTiming();
    (void)dec.finish(out);
    state.ResumeTiming();
  }
  state.counters["per_capture"] = benchmark::Counter(
      static_cast<double>(s.frames.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_StreamingSet)->Unit(benchmark::kMillisecond);

// The heaviest single update: the second capture of a pair (reads both, updates the state).
void BM_StreamingPairUpdate(benchmark::State& state) {
  const Set& s = set();
  auto dec = *StreamingDecoder::create(s.spec, s.frames, {1280, 1024}, CV_8U, {});
  for (auto _ : state) {
    state.PauseTiming();
    dec.reset();
    (void)dec.add(0, s.captures[0]);
    state.ResumeTiming();
    auto ok = dec.add(1, s.captures[1]);
    benchmark::DoNotOptimize(ok);
  }
}
BENCHMARK(BM_StreamingPairUpdate)->Unit(benchmark::kMicrosecond);

void BM_StreamingFinish(benchmark::State& state) {
  const Set& s = set();
  auto dec = *StreamingDecoder::create(s.spec, s.frames, {1280, 1024}, CV_8U, {});
  DecodeResult out;
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t i = 0; i < s.frames.size(); ++i) (void)dec.add(i, s.captures[i]);
    state.ResumeTiming();
    auto ok = dec.finish(out);
    benchmark::DoNotOptimize(ok);
  }
}
BENCHMARK(BM_StreamingFinish)->Unit(benchmark::kMillisecond);

}  // namespace
