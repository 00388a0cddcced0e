#include "vision/subpixel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vision/gray_code.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

namespace {

// Signed evidence for a bit at a pixel: positive means the bit is 1. Zero where it is exactly
// ambiguous, which is where the stripe boundary lies.
template <class T>
struct BitDiff {
  const cv::Mat* pattern;
  const cv::Mat* complement;  // empty: threshold against white + black
  const cv::Mat* white;
  const cv::Mat* black;
  float at(int x, int y) const {
    const float p = pattern->at<T>(y, x);
    if (!complement->empty()) return p - static_cast<float>(complement->at<T>(y, x));
    return 2.0f * p - static_cast<float>(white->at<T>(y, x)) -
           static_cast<float>(black->at<T>(y, x));
  }
  // The difference normalised by white - black (in [-1, 1]) and passed through atanh: a blurred
  // step sampled at pixel centres is close to tanh-shaped, so this makes it close to linear in
  // position and linear interpolation between two pixels unbiased even when the edge is sharper
  // than a pixel. Without references the raw difference is used.
  float linearised(int x, int y) const {
    const float d = at(x, y);
    if (white->empty()) return d;
    const float range = std::max(
        1.0f, static_cast<float>(white->at<T>(y, x)) - static_cast<float>(black->at<T>(y, x)));
    return std::atanh(std::clamp(d / range, -kSaturation, kSaturation));
  }
  static constexpr float kSaturation = 0.98f;
};

// One scan line of an axis: pixels i = 0..n-1 at (x0 + i*dx, y0 + i*dy).
struct Line {
  int x0, y0, dx, dy, n;
};

struct Edge {
  float pos;    // along the line, in pixels
  float value;  // code coordinate of the boundary (between codes value - 1/2 and value + 1/2)
  int segment;  // edges of one segment come from one unbroken stretch of decoded pixels
};

template <class T>
class Refiner {
 public:
  Refiner(const CodeSpec& spec, Axis axis, const SubpixelFrames& frames, cv::Mat& map, int radius)
      : code_(spec.axis(axis)),
        gray_(spec.family() == CodeFamily::kGray),
        map_(map),
        radius_(static_cast<float>(radius)) {
    const auto a = static_cast<std::size_t>(axis);
    for (int b = 0; b < code_.bits; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      diffs_[bi] = {&frames.pattern[a][bi], &frames.complement[a][bi], &frames.white,
                    &frames.black};
    }
  }

  void run(const Line& line) {
    const auto n = static_cast<std::size_t>(line.n);
    codes_.assign(n, -1);
    segment_.assign(n, -1);
    edges_.clear();
    for (int i = 0; i < line.n; ++i) {
      const float v = at(line, i);
      if (!std::isnan(v))
        codes_[static_cast<std::size_t>(i)] = static_cast<int>(std::lround(code_.codeOf(v)));
    }
    findEdges(line);
    fit(line);
  }

 private:
  // Boundaries farther apart than this between neighbouring pixels mean a depth edge or a
  // decoding error, not a steep surface.
  static constexpr int kMaxJump = 2;
  // Undecodable pixels bridged between two decoded ones.
  static constexpr int kMaxGap = 3;

  float& at(const Line& l, int i) { return map_.at<float>(l.y0 + i * l.dy, l.x0 + i * l.dx); }
  int code(int i) const { return codes_[static_cast<std::size_t>(i)]; }

  // Edges between consecutive decoded pixels (gaps of undecodable pixels allowed: on a dim or
  // dark-printed surface many pixels fail the thresholds, yet their differences still show where
  // a bit flips).
  void findEdges(const Line& l) {
    int segment = -1;
    int prev = -1;
    for (int j = 0; j < l.n; ++j) {
      if (code(j) < 0) continue;
      const bool joined = prev >= 0 && j - prev <= kMaxGap + 1 &&
                          std::abs(code(j) - code(prev)) <= kMaxJump * (j - prev);
      if (!joined) ++segment;
      segment_[static_cast<std::size_t>(j)] = segment;
      if (joined && code(j) != code(prev)) addEdges(l, prev, j, segment);
      prev = j;
    }
  }

  void addEdges(const Line& l, int from, int to, int segment) {
    const int lo = std::min(code(from), code(to)), hi = std::max(code(from), code(to));
    for (int boundary = lo + 1; boundary <= hi; ++boundary) {
      // Gray code flips one bit per boundary; plain binary flips its least significant bit at
      // every boundary (with the higher ones), and that is the finest, sharpest crossing.
      const int bit = gray_ ? grayEdgeBit(static_cast<std::uint32_t>(boundary)) : 0;
      const BitDiff<T>& d = diffs_[static_cast<std::size_t>(bit)];
      // Pattern and complement receive the same light transport, so their difference crosses
      // zero where the projected edge lies, whatever the blur, albedo or camera response
      // (Trobina, "Error model of a coded-light range sensor", ETH TR 164, 1995). Between two
      // pixel centres the crossing is found by linear interpolation.
      float pos = 0.5f * static_cast<float>(from + to);
      float d0 = d.linearised(l.x0 + from * l.dx, l.y0 + from * l.dy);
      for (int m = from; m < to; ++m) {
        const float d1 = d.linearised(l.x0 + (m + 1) * l.dx, l.y0 + (m + 1) * l.dy);
        if ((d0 > 0.0f) != (d1 > 0.0f)) {
          const float t = d0 != d1 ? d0 / (d0 - d1) : 0.5f;
          pos = static_cast<float>(m) + std::clamp(t, 0.0f, 1.0f);
          break;
        }
        d0 = d1;
      }
      edges_.push_back({pos, static_cast<float>(boundary) - 0.5f, segment});
    }
  }

  // Around each pixel the code coordinate is close to linear in position (a smooth surface seen
  // through smooth optics), so a least-squares line through the boundaries within `radius`
  // pixels, of the same segment, gives it with the edge-location noise averaged down.
  void fit(const Line& l) {
    std::size_t first = 0;
    for (int i = 0; i < l.n; ++i) {
      const int c = code(i);
      if (c < 0) continue;
      const float x = static_cast<float>(i);
      const int seg = segment_[static_cast<std::size_t>(i)];
      while (first < edges_.size() &&
             (edges_[first].segment < seg || edges_[first].pos < x - radius_))
        ++first;
      double sw = 0, sx = 0, sv = 0, sxx = 0, sxv = 0;
      float vmin = 1e30f, vmax = -1e30f;
      for (std::size_t k = first; k < edges_.size(); ++k) {
        const Edge& e = edges_[k];
        if (e.segment != seg || e.pos > x + radius_) break;
        const double dx = e.pos - x;
        sw += 1, sx += dx, sv += e.value, sxx += dx * dx, sxv += dx * e.value;
        vmin = std::min(vmin, e.value), vmax = std::max(vmax, e.value);
      }
      if (sw < 2 || vmax - vmin < 0.5f) continue;
      const double det = sw * sxx - sx * sx;
      if (det <= 1e-6) continue;
      const double v = (sxx * sv - sx * sxv) / det;  // the line's value at the pixel
      const auto lo = static_cast<double>(c) - 0.5, hi = static_cast<double>(c) + 0.5;
      at(l, i) = static_cast<float>(code_.centreOf(std::clamp(v, lo, hi)));
    }
  }

  const AxisCode& code_;
  bool gray_;
  cv::Mat& map_;
  float radius_;
  // A bit's frames: at most 16 (CodeSpec's limit), so no allocation.
  std::array<BitDiff<T>, 16> diffs_{};
  // Per-line scratch, kept by the thread between calls: a decoder refining set after set
  // allocates it once (assign() and clear() keep the capacity).
  struct Scratch {
    std::vector<int> codes, segment;
    std::vector<Edge> edges;
  };
  static Scratch& scratch() {
    thread_local Scratch s;
    return s;
  }
  std::vector<int>& codes_ = scratch().codes;
  std::vector<int>& segment_ = scratch().segment;
  std::vector<Edge>& edges_ = scratch().edges;
};

// Stripes are crossed most often along the direction the map changes most.
bool scanAlongRows(const cv::Mat& map) {
  long long along_rows = 0, along_cols = 0;
  for (int y = 0; y + 1 < map.rows; y += 4) {
    const float* r0 = map.ptr<float>(y);
    const float* r1 = map.ptr<float>(y + 1);
    for (int x = 0; x + 1 < map.cols; ++x) {
      along_rows += r0[x] != r0[x + 1] && !std::isnan(r0[x]) && !std::isnan(r0[x + 1]);
      along_cols += r0[x] != r1[x] && !std::isnan(r0[x]) && !std::isnan(r1[x]);
    }
  }
  return along_rows >= along_cols;
}

template <class T>
void refineAxis(const CodeSpec& spec, Axis axis, const SubpixelFrames& frames, cv::Mat& map,
                int radius) {
  Refiner<T> refiner(spec, axis, frames, map, radius);
  if (scanAlongRows(map)) {
    for (int y = 0; y < map.rows; ++y) refiner.run({0, y, 1, 0, map.cols});
  } else {
    for (int x = 0; x < map.cols; ++x) refiner.run({x, 0, 0, 1, map.rows});
  }
}

}  // namespace

std::expected<void, std::string> refineSubpixel(const CodeSpec& spec, const SubpixelFrames& frames,
                                                DecodeResult& result, int radius) {
  if (radius < 1 || radius > 64)
    return std::unexpected("subpixel: radius " + std::to_string(radius) + " px, expected 1 to 64");
  try {
    for (const Axis axis : {Axis::kCols, Axis::kRows}) {
      const AxisCode& code = spec.axis(axis);
      if (!code.present) continue;
      cv::Mat& map = axis == Axis::kCols ? result.col : result.row;
      const auto a = static_cast<std::size_t>(axis);
      int depth = -1;
      for (int b = 0; b < code.bits; ++b) {
        const auto bi = static_cast<std::size_t>(b);
        const cv::Mat& p = frames.pattern[a][bi];
        const cv::Mat& c = frames.complement[a][bi];
        const bool threshold = c.empty();
        if (p.empty() || p.size() != map.size() || p.channels() != 1 ||
            (!threshold && (c.size() != p.size() || c.type() != p.type())) ||
            (threshold && (frames.white.size() != p.size() || frames.black.size() != p.size() ||
                           frames.white.type() != p.type() || frames.black.type() != p.type())))
          return std::unexpected(std::string("subpixel: frames for ") + axisName(axis) + " bit " +
                                 std::to_string(b) +
                                 " missing or not the map's size, expected one-channel captures "
                                 "of " +
                                 std::to_string(map.cols) + "x" + std::to_string(map.rows));
        depth = p.depth();
      }
      if (map.type() != CV_32F)
        return std::unexpected("subpixel: map is not CV_32F, expected a decoded coordinate map");
      if (depth == CV_8U) {
        refineAxis<std::uint8_t>(spec, axis, frames, map, radius);
      } else if (depth == CV_16U) {
        refineAxis<std::uint16_t>(spec, axis, frames, map, radius);
      } else {
        return std::unexpected("subpixel: capture depth " + std::to_string(depth) +
                               ", expected CV_8U or CV_16U");
      }
    }
  } catch (const cv::Exception& e) {
    return std::unexpected("subpixel: " + openCvRefusal(e));
  }
  return {};
}

}  // namespace procam::vision
