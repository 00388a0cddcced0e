// Batch decoding: the streaming decoder's steps run band by band over every capture, so the
// state of a band stays in cache and each capture byte is read from memory once. 8-bit sets
// decided by complements (the usual case) take the fused path instead (decode_fused.hpp): the
// same per-vector steps with the state in registers.
#include <algorithm>
#include <limits>
#include <vector>

#include "vision/decode_fused.hpp"
#include "vision/decode_plan.hpp"
#include "vision/decoder.hpp"
#include "vision/opencv_error.hpp"
#include "vision/subpixel.hpp"

namespace procam::vision {

namespace {

using detail::DecodePlan;

// 32 Ki pixels per band: the band's state and scratch (about 0.4 MiB) stay in L2 while every
// capture's band streams through once; longer runs per capture also suit the prefetchers.
constexpr std::size_t kBandPixels = 32768;

template <class T>
std::expected<void, std::string> decodeBands(const DecodePlan& plan,
                                             std::span<const cv::Mat> captures, DecodeResult& out) {
  const cv::Size size = captures.front().size();
  const auto width = static_cast<std::size_t>(size.width);
  const int band_rows = static_cast<int>(std::max<std::size_t>(1, kBandPixels / width));
  const std::size_t band = width * static_cast<std::size_t>(band_rows);

  // The band state lives as long as the thread: a unit or a bench decoding set after set
  // allocates it once (the fused path keeps its state in registers and needs none). resize()
  // keeps the capacity, so a smaller set after a larger one allocates nothing either.
  struct Workspace {
    std::vector<T> range, margin;
    std::vector<kernels::Wide<T>> sum;
    std::vector<std::uint8_t> code[kAxisCount][2];
    detail::FinishScratch scratch;
  };
  thread_local Workspace ws;
  std::vector<T>& range = ws.range;
  std::vector<T>& margin = ws.margin;
  std::vector<kernels::Wide<T>>& sum = ws.sum;
  auto& code = ws.code;
  range.resize(plan.hasReferences() ? band : 0);
  margin.resize(band);
  sum.resize(plan.need_sum ? band : 0);
  detail::StatePlanes<T> state;
  state.range = range.empty() ? nullptr : range.data();
  state.sum = sum.empty() ? nullptr : sum.data();
  state.margin = margin.data();
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const auto a = static_cast<std::size_t>(axis);
    for (int p = 0; p < plan.codePlanes(axis); ++p) {
      code[a][p].resize(band);
      state.code[a][static_cast<std::size_t>(p)] = code[a][p].data();
    }
  }
  detail::FinishScratch& scratch = ws.scratch;
  scratch.reserve(band);
  detail::prepareResult(plan, size, out);

  for (int y0 = 0; y0 < size.height; y0 += band_rows) {
    const int rows = std::min(band_rows, size.height - y0);
    const std::size_t n = width * static_cast<std::size_t>(rows);
    detail::clearState(state, n);
    auto eachRow = [&](auto&& fn) {
      for (int r = 0; r < rows; ++r)
        fn(detail::offsetBy(state, static_cast<std::size_t>(r) * width), y0 + r);
    };
    if (plan.hasReferences()) {
      const cv::Mat& w = captures[static_cast<std::size_t>(plan.white)];
      const cv::Mat& b = captures[static_cast<std::size_t>(plan.black)];
      eachRow([&](const auto& s, int y) {
        detail::applyReferences(s, w.ptr<T>(y), b.ptr<T>(y), width);
      });
    }
    for (const Axis axis : {Axis::kCols, Axis::kRows}) {
      const AxisCode& code_axis = plan.spec.axis(axis);
      if (!code_axis.present) continue;
      for (int bit = code_axis.bits - 1; bit >= 0; --bit) {
        const detail::BitSource& src =
            plan.bits[static_cast<std::size_t>(axis)][static_cast<std::size_t>(bit)];
        const cv::Mat& p = captures[static_cast<std::size_t>(src.pattern)];
        const cv::Mat* c = src.decision != BitDecision::kThreshold
                               ? &captures[static_cast<std::size_t>(src.complement)]
                               : nullptr;
        eachRow([&](const auto& s, int y) {
          detail::applyBit(plan, s, axis, bit, p.ptr<T>(y), c ? c->ptr<T>(y) : nullptr, width);
        });
      }
    }
    const std::size_t off = static_cast<std::size_t>(y0) * width;
    detail::OutputRun run{out.col.empty() ? nullptr : out.col.ptr<float>() + off,
                          out.row.empty() ? nullptr : out.row.ptr<float>() + off,
                          out.mask.ptr<std::uint8_t>() + off, out.confidence.ptr<float>() + off};
    detail::finishRun(plan, state, run, scratch, n);
  }
  return {};
}

// Sub-pixel refinement of the integer maps in `out` (when asked for), from the captures.
std::expected<void, std::string> refine(const DecodePlan& plan, std::span<const cv::Mat> captures,
                                        DecodeResult& out) {
  if (plan.options.subpixel) {
    SubpixelFrames frames;
    if (plan.hasReferences()) {
      frames.white = captures[static_cast<std::size_t>(plan.white)];
      frames.black = captures[static_cast<std::size_t>(plan.black)];
    }
    for (const Axis axis : {Axis::kCols, Axis::kRows}) {
      const auto a = static_cast<std::size_t>(axis);
      for (int bit = 0; bit < plan.spec.axis(axis).bits; ++bit) {
        const auto bi = static_cast<std::size_t>(bit);
        const detail::BitSource& src = plan.bits[a][bi];
        frames.pattern[a][bi] = captures[static_cast<std::size_t>(src.pattern)];
        if (src.decision != BitDecision::kThreshold)
          frames.complement[a][bi] = captures[static_cast<std::size_t>(src.complement)];
      }
    }
    return refineSubpixel(plan.spec, frames, out, plan.options.subpixel_radius);
  }
  return {};
}

}  // namespace

std::expected<void, std::string> decode(const CodeSpec& spec, std::span<const FrameTag> frames,
                                        std::span<const cv::Mat> captures,
                                        const DecodeOptions& options, DecodeResult& out) {
  auto plan = DecodePlan::make(spec, std::vector<FrameTag>(frames.begin(), frames.end()), options);
  if (!plan) return std::unexpected(plan.error());
  if (captures.size() != frames.size())
    return std::unexpected("decode: " + std::to_string(captures.size()) + " captures, expected " +
                           std::to_string(frames.size()) + " (one per frame of the layout)");
  const cv::Mat& first = captures.front();
  for (std::size_t i = 0; i < captures.size(); ++i) {
    const cv::Mat& c = captures[i];
    const std::string which =
        "decode: capture " + std::to_string(i) + " (" + frameName(frames[i]) + ")";
    if (c.empty()) return std::unexpected(which + " is empty, expected an image");
    if (c.channels() != 1 || (c.depth() != CV_8U && c.depth() != CV_16U))
      return std::unexpected(which + " has " + std::to_string(c.channels()) +
                             " channel(s) of depth " + std::to_string(c.depth()) +
                             ", expected one channel of 8 or 16 bits");
    if (c.size() != first.size() || c.type() != first.type())
      return std::unexpected(which + " is " + std::to_string(c.cols) + "x" +
                             std::to_string(c.rows) + " of type " + std::to_string(c.type()) +
                             ", expected " + std::to_string(first.cols) + "x" +
                             std::to_string(first.rows) + " of type " +
                             std::to_string(first.type()) + " like capture 0");
  }
  try {
    if (detail::fusedApplies(*plan, first)) {
      detail::prepareResult(*plan, first.size(), out);
      detail::decodeFused(*plan, captures, out);
    } else if (auto ok = first.depth() == CV_8U ? decodeBands<std::uint8_t>(*plan, captures, out)
                                                : decodeBands<std::uint16_t>(*plan, captures, out);
               !ok) {
      return ok;
    }
    return refine(*plan, captures, out);
  } catch (const cv::Exception& e) {
    return std::unexpected("decode: " + openCvRefusal(e));
  } catch (const std::bad_alloc&) {
    return std::unexpected("decode: out of memory");
  }
}

std::expected<DecodeResult, std::string> decode(const CodeSpec& spec,
                                                std::span<const FrameTag> frames,
                                                std::span<const cv::Mat> captures,
                                                const DecodeOptions& options) {
  DecodeResult out;
  if (auto ok = decode(spec, frames, captures, options, out); !ok)
    return std::unexpected(ok.error());
  return out;
}

}  // namespace procam::vision
