#include "vision/decode_fused.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "vision/decode_simd.hpp"

namespace procam::vision::detail {

namespace {

// Software prefetch distance in bytes of each capture (3 cache lines ahead). A pass reads each
// of its captures for one row (1280 bytes in the benchmark) before the next pass takes others:
// short runs for the hardware prefetchers. With the prefetch a 1280x1024 set decoded in 5.3-6.0
// ms against 6.6-9.0 ms without (CPU time, best of 10, 2-vCPU VM under load; docs/decoding.md).
constexpr int kAhead = 192;

// The address is formed as an integer: it may lie past the end of the capture, where pointer
// arithmetic would be undefined (a prefetch of any address is harmless, it never faults).
inline void prefetch(const std::uint8_t* row, int x) {
  const auto address = reinterpret_cast<std::uintptr_t>(row) + static_cast<std::uintptr_t>(x);
  // GCC and Clang on every target (prefetcht0 on x86-64, PRFM on ARM).
  __builtin_prefetch(reinterpret_cast<const void*>(address + kAhead), 0, 3);
}

// One bit's frames and its value in its byte of the word.
struct Pair {
  int pattern = -1;
  int complement = -1;
  cv::v_uint8x16 bit;
};

// The pairs grouped by the byte of the word they fill (group 2 * axis + byte, MSB first), so
// that every pass updates a single zero-bit plane.
struct Pairs {
  std::array<Pair, 2 * 16> pair{};
  std::array<int, 2 * kAxisCount + 1> begin{};
};

Pairs groupPairs(const DecodePlan& plan) {
  Pairs g;
  int count = 0;
  for (int group = 0; group < 2 * kAxisCount; ++group) {
    g.begin[static_cast<std::size_t>(group)] = count;
    const auto axis = static_cast<Axis>(group / 2);
    const AxisCode& code = plan.spec.axis(axis);
    if (!code.present) continue;
    for (int bit = code.bits - 1; bit >= 0; --bit) {
      if (bit / 8 != group % 2) continue;
      const BitSource& src =
          plan.bits[static_cast<std::size_t>(axis)][static_cast<std::size_t>(bit)];
      g.pair[static_cast<std::size_t>(count++)] = {
          src.pattern, src.complement, cv::v_setall_u8(static_cast<std::uint8_t>(1u << (bit % 8)))};
    }
  }
  g.begin[2 * kAxisCount] = count;
  return g;
}

}  // namespace

bool fusedApplies(const DecodePlan& plan, const cv::Mat& first) {
  if (first.depth() != CV_8U || first.cols < simd::kLanes || !vectorFinish(plan)) return false;
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const AxisCode& code = plan.spec.axis(axis);
    if (!code.present) continue;
    for (int bit = 0; bit < code.bits; ++bit)
      if (plan.bits[static_cast<std::size_t>(axis)][static_cast<std::size_t>(bit)].decision !=
          BitDecision::kComplement)
        return false;
  }
  return true;
}

namespace {

// Pairs [begin, end) of one zero-bit plane (2 * axis + byte) that one pass applies together.
struct Pass {
  int begin = 0, end = 0, plane = 0;
};

// Row pointers of every capture and output at one image row, and the row's state in L1.
struct Row {
  std::array<const std::uint8_t*, 2 * 16> pattern{}, complement{};
  const std::uint8_t* white = nullptr;
  const std::uint8_t* black = nullptr;
  float* col = nullptr;
  float* row = nullptr;
  std::uint8_t* mask = nullptr;
  float* confidence = nullptr;
  std::uint8_t* margin = nullptr;
  std::array<std::uint8_t*, 2 * kAxisCount> zeros{};
};

// Prefetches the line `ahead` bytes past x of every capture the pass reads.
void prefetchPass(const Row& r, const Pass& pass, int x) {
  for (int i = pass.begin; i < pass.end; ++i) {
    const auto u = static_cast<std::size_t>(i);
    prefetch(r.pattern[u], x);
    prefetch(r.complement[u], x);
  }
}

// One pass over a row: the pass's pairs applied to each vector of the row's state in turn. The
// last vector overlaps the one before when the width is not a multiple of 16: min and OR give
// the same state when a pixel is updated twice by the same bits.
void applyPass(const Pairs& g, const Row& r, const Pass& pass, bool first, bool first_plane,
               int width) {
  std::uint8_t* zeros = r.zeros[static_cast<std::size_t>(pass.plane)];
  for (int x = 0; x < width; x += simd::kLanes) {
    x = std::min(x, width - simd::kLanes);
    if (x % 64 == 0) prefetchPass(r, pass, x);
    cv::v_uint8x16 m = first ? cv::v_setall_u8(0xFF) : cv::v_load(r.margin + x);
    cv::v_uint8x16 z = first_plane ? cv::v_setzero_u8() : cv::v_load(zeros + x);
    for (int i = pass.begin; i < pass.end; ++i) {
      const auto u = static_cast<std::size_t>(i);
      simd::pairStep(cv::v_load(r.pattern[u] + x), cv::v_load(r.complement[u] + x), g.pair[u].bit,
                     m, z);
    }
    cv::v_store(r.margin + x, m);
    cv::v_store(zeros + x, z);
  }
}

void finishRow(const simd::FinishConsts& k, const Row& r, int width) {
  const cv::v_uint8x16 zero = cv::v_setzero_u8();
  for (int x = 0; x < width; x += simd::kLanes) {
    x = std::min(x, width - simd::kLanes);
    if (k.refs && x % 64 == 0) {
      prefetch(r.white, x);
      prefetch(r.black, x);
    }
    simd::AxisZeros z[kAxisCount];
    for (std::size_t a = 0; a < kAxisCount; ++a) {
      z[a].lo = r.zeros[2 * a] ? cv::v_load(r.zeros[2 * a] + x) : zero;
      z[a].hi = r.zeros[2 * a + 1] ? cv::v_load(r.zeros[2 * a + 1] + x) : zero;
    }
    const cv::v_uint8x16 range = k.refs ? cv::v_load(r.white + x) - cv::v_load(r.black + x) : zero;
    simd::finishVector(k, cv::v_load(r.margin + x), range, z, r.col ? r.col + x : nullptr,
                       r.row ? r.row + x : nullptr, r.mask + x, r.confidence + x);
  }
}

}  // namespace

void decodeFused(const DecodePlan& plan, std::span<const cv::Mat> captures, DecodeResult& out) {
  const simd::FinishConsts k = finishConsts(plan);
  const Pairs g = groupPairs(plan);
  const int width = captures.front().cols;
  // Passes of at most kPairsPerPass pairs: 8 capture rows read in lockstep plus the state fit
  // the ways of an L1 set even when every capture starts at the same offset in its pages
  // (separately allocated images do), and the state is loaded and stored once per pass, not
  // once per bit.
  constexpr int kPairsPerPass = 4;
  std::vector<Pass> passes;
  for (int plane = 0; plane < 2 * kAxisCount; ++plane)
    for (int b = g.begin[static_cast<std::size_t>(plane)];
         b < g.begin[static_cast<std::size_t>(plane) + 1]; b += kPairsPerPass)
      passes.push_back(
          {b, std::min(b + kPairsPerPass, g.begin[static_cast<std::size_t>(plane) + 1]), plane});
  // One row of state: margin and the zero-bit planes the code uses.
  std::vector<std::uint8_t> state(static_cast<std::size_t>(width) * (1 + 2 * kAxisCount));
  Row r;
  r.margin = state.data();
  for (std::size_t plane = 0; plane < 2 * kAxisCount; ++plane)
    if (g.begin[plane] < g.begin[plane + 1])
      r.zeros[plane] = state.data() + static_cast<std::size_t>(width) * (1 + plane);
  for (int y = 0; y < captures.front().rows; ++y) {
    for (int i = 0; i < g.begin.back(); ++i) {
      const Pair& pr = g.pair[static_cast<std::size_t>(i)];
      r.pattern[static_cast<std::size_t>(i)] =
          captures[static_cast<std::size_t>(pr.pattern)].ptr<std::uint8_t>(y);
      r.complement[static_cast<std::size_t>(i)] =
          captures[static_cast<std::size_t>(pr.complement)].ptr<std::uint8_t>(y);
    }
    r.white =
        k.refs ? captures[static_cast<std::size_t>(plan.white)].ptr<std::uint8_t>(y) : nullptr;
    r.black =
        k.refs ? captures[static_cast<std::size_t>(plan.black)].ptr<std::uint8_t>(y) : nullptr;
    r.col = out.col.empty() ? nullptr : out.col.ptr<float>(y);
    r.row = out.row.empty() ? nullptr : out.row.ptr<float>(y);
    r.mask = out.mask.ptr<std::uint8_t>(y);
    r.confidence = out.confidence.ptr<float>(y);
    for (std::size_t p = 0; p < passes.size(); ++p)
      applyPass(g, r, passes[p], p == 0, p == 0 || passes[p].plane != passes[p - 1].plane, width);
    finishRow(k, r, width);
  }
}

}  // namespace procam::vision::detail
