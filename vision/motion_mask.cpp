#include "vision/motion_mask.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <vector>

namespace procam::vision {
namespace {

// E[z^2 | |z| < 1.2816] of a standard normal: the mean square of the smallest 80 % of normal
// differences is this fraction of their variance.
constexpr double kTrimmedNormalSquare = 0.43770;
constexpr double kKeep = 0.8;
// A bin whose variance is more than this many times the line's is changed pixels, not noise.
constexpr double kOutlierBinRatio = 2.0;
constexpr int kBins = 32;
constexpr std::size_t kMinBinPixels = 64;
constexpr double kQuantisationVar = 1.0 / 12.0;

// motionThreshold at a pixel's level: for 8-bit images computed once per level for the whole
// image instead of twice per pixel (the same doubles, so the same decisions; a capture's check
// against its references was most of the hidden scan's time per capture).
template <typename T>
class LevelThresholds {
 public:
  LevelThresholds(const NoiseModel& noise, const MotionOptions& o) : noise_(noise), o_(o) {
    if constexpr (kTabled)
      for (int l = 0; l < 256; ++l)
        table_[static_cast<std::size_t>(l)] = motionThreshold(noise, o, static_cast<double>(l));
  }
  double operator()(T level) const {
    if constexpr (kTabled)
      return table_[level];
    else
      return motionThreshold(noise_, o_, static_cast<double>(level));
  }

 private:
  static constexpr bool kTabled = std::is_same_v<T, std::uint8_t>;
  const NoiseModel& noise_;
  const MotionOptions& o_;
  std::array<double, kTabled ? 256 : 1> table_{};
};

cv::Mat asFloat(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return f;
}

// The pixels of one level bin: their differences as floats (any input), or, for integer
// captures, as a count per difference (the same order statistics without sorting).
struct Bin {
  std::vector<float> abs_diff;
  std::vector<std::uint32_t> count;  // [d]: pixels whose difference is d
  std::size_t n = 0;
  double level_sum = 0;
};

// The sum of the squares of the bin's `keep` smallest differences (integers when counted, so
// the sum is exact in any order, and equal to the sorted floats' sum).
double smallestSquares(Bin& bin, std::size_t keep) {
  double sq = 0;
  if (bin.count.empty()) {
    std::nth_element(bin.abs_diff.begin(), bin.abs_diff.begin() + static_cast<long>(keep),
                     bin.abs_diff.end());
    for (std::size_t i = 0; i < keep; ++i)
      sq += static_cast<double>(bin.abs_diff[i]) * bin.abs_diff[i];
    return sq;
  }
  std::size_t left = keep;
  for (std::size_t d = 0; d < bin.count.size() && left > 0; ++d) {
    const std::size_t take = std::min<std::size_t>(left, bin.count[d]);
    sq += static_cast<double>(take) * static_cast<double>(d * d);
    left -= take;
  }
  return sq;
}

void collect(const cv::Mat& a, const cv::Mat& b, double bin_width, std::vector<Bin>& bins) {
  const cv::Mat fa = asFloat(a), fb = asFloat(b);
  for (int y = 0; y < fa.rows; ++y) {
    const float* pa = fa.ptr<float>(y);
    const float* pb = fb.ptr<float>(y);
    for (int x = 0; x < fa.cols; ++x) {
      const double level = 0.5 * (pa[x] + pb[x]);
      const int i = std::clamp(static_cast<int>(level / bin_width), 0, kBins - 1);
      bins[static_cast<std::size_t>(i)].abs_diff.push_back(std::abs(pa[x] - pb[x]));
      ++bins[static_cast<std::size_t>(i)].n;
      bins[static_cast<std::size_t>(i)].level_sum += level;
    }
  }
}

double maxLevel(const cv::Mat& m) {
  if (m.empty()) return 0;
  double lo = 0, hi = 0;
  cv::minMaxLoc(m.reshape(1), &lo, &hi);
  return hi;
}

template <typename T>
void markChange(const cv::Mat& a, const cv::Mat& b, const NoiseModel& noise, const MotionOptions& o,
                cv::Mat& mask) {
  const LevelThresholds<T> threshold(noise, o);
  for (int y = 0; y < a.rows; ++y) {
    const T* pa = a.ptr<T>(y);
    const T* pb = b.ptr<T>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) {
      const double va = pa[x], vb = pb[x];
      if (std::abs(va - vb) > threshold(std::max(pa[x], pb[x]))) m[x] = 255;
    }
  }
}

// 8-bit captures: the thresholds as integer bounds per reference level, so that the per-pixel
// test is two integer comparisons (the decode task runs it on every code capture). For an
// integer c and a real x, c > x exactly when c >= floor(x) + 1, and c < x when c <= ceil(x) - 1.
std::size_t markOutside8(const cv::Mat& v, const cv::Mat& white, const cv::Mat& black,
                         const NoiseModel& noise, const MotionOptions& o, cv::Mat& mask) {
  const LevelThresholds<std::uint8_t> threshold(noise, o);
  std::array<int, 256> above{}, below{};  // outside: c >= above[w] or c <= below[b]
  for (int l = 0; l < 256; ++l) {
    const auto level = static_cast<std::uint8_t>(l);
    above[static_cast<std::size_t>(l)] =
        static_cast<int>(std::floor(static_cast<double>(l) + threshold(level))) + 1;
    below[static_cast<std::size_t>(l)] =
        static_cast<int>(std::ceil(static_cast<double>(l) - threshold(level))) - 1;
  }
  std::size_t marked = 0;
  for (int y = 0; y < v.rows; ++y) {
    const std::uint8_t* pv = v.ptr<std::uint8_t>(y);
    const std::uint8_t* pw = white.ptr<std::uint8_t>(y);
    const std::uint8_t* pb = black.ptr<std::uint8_t>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < v.cols; ++x) {
      const int c = pv[x];
      const bool outside = c >= above[pw[x]] || c <= below[pb[x]];
      const bool newly = outside && m[x] == 0;
      marked += static_cast<std::size_t>(newly);
      m[x] = newly ? std::uint8_t{255} : m[x];
    }
  }
  return marked;
}

template <typename T>
std::size_t markOutside(const cv::Mat& v, const cv::Mat& white, const cv::Mat& black,
                        const NoiseModel& noise, const MotionOptions& o, cv::Mat& mask) {
  if constexpr (std::is_same_v<T, std::uint8_t>)
    return markOutside8(v, white, black, noise, o, mask);
  std::size_t marked = 0;
  const LevelThresholds<T> threshold(noise, o);
  for (int y = 0; y < v.rows; ++y) {
    const T* pv = v.ptr<T>(y);
    const T* pw = white.ptr<T>(y);
    const T* pb = black.ptr<T>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < v.cols; ++x) {
      if (m[x]) continue;
      const double c = pv[x], w = pw[x], b = pb[x];
      if (c > w + threshold(pw[x]) || c < b - threshold(pb[x])) {
        m[x] = 255;
        ++marked;
      }
    }
  }
  return marked;
}

// Whether a capture's level lies beyond the noise of both the white and the black reference:
// no stripe of this set can have given it.
bool awayFromBoth(double c, double w, double b, const NoiseModel& noise, const MotionOptions& o) {
  return std::abs(c - w) > motionThreshold(noise, o, std::max(c, w)) &&
         std::abs(c - b) > motionThreshold(noise, o, std::max(c, b));
}

template <typename T>
std::size_t markBetween(const cv::Mat& v, const cv::Mat& white, const cv::Mat& black,
                        const cv::Mat& only, const NoiseModel& noise, const MotionOptions& o,
                        cv::Mat& mask) {
  std::size_t marked = 0;
  for (int y = 0; y < v.rows; ++y) {
    const T* pv = v.ptr<T>(y);
    const T* pw = white.ptr<T>(y);
    const T* pb = black.ptr<T>(y);
    const std::uint8_t* q = only.ptr<std::uint8_t>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < v.cols; ++x) {
      if (m[x] || !q[x]) continue;
      if (awayFromBoth(pv[x], pw[x], pb[x], noise, o)) {
        m[x] = 255;
        ++marked;
      }
    }
  }
  return marked;
}

template <typename T>
std::size_t markBetweenEdges(const cv::Mat& v, const cv::Mat& white, const cv::Mat& black,
                             const cv::Mat& only, const cv::Mat& coord, const cv::Mat& footprint,
                             const std::vector<float>& edge, const NoiseModel& noise,
                             const MotionOptions& o, cv::Mat& mask) {
  std::size_t marked = 0;
  const int last = static_cast<int>(edge.size()) - 1;
  for (int y = 0; y < v.rows; ++y) {
    const T* pv = v.ptr<T>(y);
    const T* pw = white.ptr<T>(y);
    const T* pb = black.ptr<T>(y);
    const std::uint8_t* q = only.ptr<std::uint8_t>(y);
    const float* u = coord.ptr<float>(y);
    const float* f = footprint.ptr<float>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < v.cols; ++x) {
      if (m[x] || !q[x] || !std::isfinite(u[x])) continue;
      const int i = std::clamp(static_cast<int>(std::lround(u[x])), 0, last);
      if (edge[static_cast<std::size_t>(i)] < o.edge_margin_camera_pixels * f[x]) continue;
      if (awayFromBoth(pv[x], pw[x], pb[x], noise, o)) {
        m[x] = 255;
        ++marked;
      }
    }
  }
  return marked;
}

void ensureMask(cv::Mat& mask, cv::Size size) {
  if (mask.empty() || mask.size() != size || mask.type() != CV_8UC1)
    mask = cv::Mat::zeros(size, CV_8UC1);
}

bool sameShape(const cv::Mat& a, const cv::Mat& b) {
  return !a.empty() && a.size() == b.size() && a.type() == b.type() && a.channels() == 1;
}

std::string thousands(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3)
    s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

}  // namespace

double NoiseModel::sigma(double level) const {
  return std::sqrt(std::max(read_var + gain * std::max(level, 0.0), kQuantisationVar));
}

namespace {

NoiseModel fitNoise(std::vector<Bin>& bins);

// estimateNoise(code, reference) of an integer capture, with the reference (white where the
// plane lights the pixel, black elsewhere) taken per pixel and the differences counted: the
// same bins, levels and order statistics as through float images, a tenth of the time.
template <typename T>
NoiseModel noiseFromCode(const cv::Mat& code, const cv::Mat& white, const cv::Mat& black) {
  const auto reference = [](T c, T w, T b) {
    return 2u * c >= static_cast<unsigned>(w) + b ? w : b;  // c >= 0.5 * (w + b)
  };
  unsigned top = 0;
  for (int y = 0; y < code.rows; ++y) {
    const T* pc = code.ptr<T>(y);
    const T* pw = white.ptr<T>(y);
    const T* pb = black.ptr<T>(y);
    for (int x = 0; x < code.cols; ++x)
      top = std::max({top, static_cast<unsigned>(pc[x]),
                      static_cast<unsigned>(reference(pc[x], pw[x], pb[x]))});
  }
  // A pixel's level is half the sum of its two values: its bin, per sum, as the float path's
  // division gives it.
  const double bin_width = (top + 1.0) / kBins;
  std::vector<std::uint8_t> bin_of(2 * static_cast<std::size_t>(top) + 1);
  for (std::size_t sum = 0; sum < bin_of.size(); ++sum)
    bin_of[sum] = static_cast<std::uint8_t>(
        std::clamp(static_cast<int>(0.5 * static_cast<double>(sum) / bin_width), 0, kBins - 1));
  std::vector<Bin> bins(kBins);
  for (Bin& bin : bins) bin.count.assign(static_cast<std::size_t>(top) + 1, 0u);
  // Per bin the sum of a + r in integers: the float path's sum of the levels (halves of it)
  // is exact in doubles at these sizes, so the two agree, without a floating-point add chained
  // through every pixel (the loop's cost).
  std::array<std::uint64_t, kBins> sums{};
  for (int y = 0; y < code.rows; ++y) {
    const T* pc = code.ptr<T>(y);
    const T* pw = white.ptr<T>(y);
    const T* pb = black.ptr<T>(y);
    for (int x = 0; x < code.cols; ++x) {
      const unsigned a = pc[x], r = reference(pc[x], pw[x], pb[x]);
      const std::uint8_t b = bin_of[a + r];
      Bin& bin = bins[b];
      ++bin.count[a > r ? a - r : r - a];
      ++bin.n;
      sums[b] += a + r;
    }
  }
  for (int b = 0; b < kBins; ++b)
    bins[static_cast<std::size_t>(b)].level_sum =
        0.5 * static_cast<double>(sums[static_cast<std::size_t>(b)]);
  return fitNoise(bins);
}

}  // namespace

NoiseModel estimateNoise(const cv::Mat& a, const cv::Mat& b, const cv::Mat& a2, const cv::Mat& b2) {
  NoiseModel model;
  if (!sameShape(a, b)) return model;
  const bool second = sameShape(a2, b2);
  const double top = std::max(
      {maxLevel(a), maxLevel(b), second ? maxLevel(a2) : 0.0, second ? maxLevel(b2) : 0.0});
  const double bin_width = (top + 1.0) / kBins;
  std::vector<Bin> bins(kBins);
  collect(a, b, bin_width, bins);
  if (second) collect(a2, b2, bin_width, bins);
  return fitNoise(bins);
}

namespace {

NoiseModel fitNoise(std::vector<Bin>& bins) {
  NoiseModel model;
  // Per bin: the robust variance of one capture (half that of the difference of two).
  struct Point {
    double level, var, weight;
  };
  std::vector<Point> points;
  for (Bin& bin : bins) {
    const std::size_t n = bin.n;
    if (n < kMinBinPixels) continue;
    const auto keep = static_cast<std::size_t>(kKeep * static_cast<double>(n));
    const double sq = smallestSquares(bin, keep);
    const double var =
        sq / static_cast<double>(std::max<std::size_t>(keep, 1)) / kTrimmedNormalSquare / 2.0;
    points.push_back({bin.level_sum / static_cast<double>(n), var, static_cast<double>(n)});
    model.samples += n;
  }
  // A weighted least-squares line; then the bin furthest above it is dropped while it is more
  // than kOutlierBinRatio above: changed pixels gather in bins of their own level (a bright
  // person against a dim wall), where trimming within the bin cannot reach them.
  for (;;) {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const Point& p : points) {
      sw += p.weight;
      sx += p.weight * p.level;
      sy += p.weight * p.var;
      sxx += p.weight * p.level * p.level;
      sxy += p.weight * p.level * p.var;
    }
    if (sw <= 0) return model;
    const double det = sw * sxx - sx * sx;
    double gain = det > 1e-9 * sw * sw ? (sw * sxy - sx * sy) / det : 0.0;
    double read = (sy - gain * sx) / sw;
    if (gain < 0) {  // noise cannot fall with light: a flat line through the mean
      gain = 0;
      read = sy / sw;
    }
    model.gain = gain;
    model.read_var = std::max(read, kQuantisationVar);
    if (points.size() <= 2) return model;
    std::size_t worst = 0;
    double worst_ratio = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double ratio =
          points[i].var / (model.sigma(points[i].level) * model.sigma(points[i].level));
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = i;
      }
    }
    if (worst_ratio <= kOutlierBinRatio) return model;
    model.samples -= static_cast<std::size_t>(points[worst].weight);
    points.erase(points.begin() + static_cast<long>(worst));
  }
}

}  // namespace

NoiseModel estimateNoiseFromCode(const cv::Mat& code, const cv::Mat& white, const cv::Mat& black) {
  if (!sameShape(code, white) || !sameShape(code, black)) return {};
  if (code.depth() == CV_8U) return noiseFromCode<std::uint8_t>(code, white, black);
  if (code.depth() == CV_16U) return noiseFromCode<std::uint16_t>(code, white, black);
  cv::Mat c = asFloat(code), w = asFloat(white), b = asFloat(black);
  cv::Mat lit = c >= 0.5 * (w + b);
  cv::Mat ref = b.clone();
  w.copyTo(ref, lit);
  return estimateNoise(c, ref);
}

double motionThreshold(const NoiseModel& noise, const MotionOptions& o, double level) {
  return o.k_sigma * std::sqrt(2.0) * noise.sigma(level) + o.margin_levels +
         o.relative_margin * std::max(level, 0.0);
}

void markReferenceChange(const cv::Mat& white, const cv::Mat& black, const cv::Mat& white_after,
                         const cv::Mat& black_after, const NoiseModel& noise,
                         const MotionOptions& options, cv::Mat& mask) {
  if (!sameShape(white, white_after)) return;
  ensureMask(mask, white.size());
  const bool wide = white.depth() == CV_16U;
  if (wide)
    markChange<std::uint16_t>(white, white_after, noise, options, mask);
  else
    markChange<std::uint8_t>(white, white_after, noise, options, mask);
  if (!sameShape(black, black_after) || !sameShape(black, white)) return;
  if (wide)
    markChange<std::uint16_t>(black, black_after, noise, options, mask);
  else
    markChange<std::uint8_t>(black, black_after, noise, options, mask);
}

std::size_t markOutsideReferences(const cv::Mat& capture, const cv::Mat& white,
                                  const cv::Mat& black, const NoiseModel& noise,
                                  const MotionOptions& options, cv::Mat& mask) {
  if (!sameShape(capture, white) || !sameShape(capture, black)) return 0;
  ensureMask(mask, capture.size());
  if (capture.depth() == CV_16U)
    return markOutside<std::uint16_t>(capture, white, black, noise, options, mask);
  if (capture.depth() == CV_8U)
    return markOutside<std::uint8_t>(capture, white, black, noise, options, mask);
  return 0;
}

std::size_t markBetweenReferences(const cv::Mat& capture, const cv::Mat& white,
                                  const cv::Mat& black, const cv::Mat& only,
                                  const NoiseModel& noise, const MotionOptions& options,
                                  cv::Mat& mask) {
  if (!sameShape(capture, white) || !sameShape(capture, black)) return 0;
  if (only.size() != capture.size() || only.type() != CV_8UC1) return 0;
  ensureMask(mask, capture.size());
  if (capture.depth() == CV_16U)
    return markBetween<std::uint16_t>(capture, white, black, only, noise, options, mask);
  if (capture.depth() == CV_8U)
    return markBetween<std::uint8_t>(capture, white, black, only, noise, options, mask);
  return 0;
}

std::vector<float> stripeEdgeDistance(const cv::Mat& plane, Axis axis) {
  if (plane.empty() || plane.type() != CV_8UC1) return {};
  const bool cols = axis == Axis::kCols;
  const int n = cols ? plane.cols : plane.rows;
  auto value = [&](int i) {
    return cols ? plane.at<std::uint8_t>(plane.rows / 2, i)
                : plane.at<std::uint8_t>(i, plane.cols / 2);
  };
  // Edges sit half-way between pixels whose values differ, and at both ends of the image.
  std::vector<float> d(static_cast<std::size_t>(n));
  float since = 0.5f;  // from the left end
  for (int i = 0; i < n; ++i) {
    if (i > 0) since = value(i) != value(i - 1) ? 0.5f : since + 1.0f;
    d[static_cast<std::size_t>(i)] = since;
  }
  float until = 0.5f;  // to the right end
  for (int i = n - 1; i >= 0; --i) {
    if (i < n - 1) until = value(i) != value(i + 1) ? 0.5f : until + 1.0f;
    d[static_cast<std::size_t>(i)] = std::min(d[static_cast<std::size_t>(i)], until);
  }
  return d;
}

cv::Mat codeFootprint(const cv::Mat& coord, double max_px, const cv::Mat& only) {
  cv::Mat out(coord.size(), CV_32F, cv::Scalar(static_cast<float>(max_px)));
  if (coord.type() != CV_32FC1) return out;
  const bool selected = !only.empty() && only.size() == coord.size() && only.type() == CV_8UC1;
  const auto at = [&](int y, int x) {
    return x >= 0 && y >= 0 && x < coord.cols && y < coord.rows
               ? coord.at<float>(y, x)
               : std::numeric_limits<float>::quiet_NaN();
  };
  // One axis's derivative: central where both neighbours are valid, else one-sided. `linear`:
  // central, and the second difference small beside the first (plus a pixel of code noise).
  const auto derivative = [](float c, float lo, float hi, bool& ok, bool& linear) {
    ok = true;
    linear = false;
    if (std::isfinite(lo) && std::isfinite(hi)) {
      const double g = 0.5 * (hi - lo);
      linear = std::abs(static_cast<double>(hi) + lo - 2.0 * c) <= 0.5 * std::abs(g) + 1.0;
      return g;
    }
    if (std::isfinite(hi)) return static_cast<double>(hi - c);
    if (std::isfinite(lo)) return static_cast<double>(c - lo);
    ok = false;
    return 0.0;
  };
  for (int y = 0; y < coord.rows; ++y)
    for (int x = 0; x < coord.cols; ++x) {
      if (selected && only.at<std::uint8_t>(y, x) == 0) continue;
      const float c = coord.at<float>(y, x);
      if (!std::isfinite(c)) continue;
      bool okx = false, oky = false, linx = false, liny = false;
      const double gx = derivative(c, at(y, x - 1), at(y, x + 1), okx, linx);
      const double gy = derivative(c, at(y - 1, x), at(y + 1, x), oky, liny);
      if (!okx && !oky) continue;
      const double g = std::max(std::sqrt(gx * gx + gy * gy), 0.5);
      out.at<float>(y, x) = static_cast<float>(linx && liny ? g : std::min(g, max_px));
    }
  return out;
}

std::size_t markBetweenAwayFromEdges(const cv::Mat& capture, const cv::Mat& white,
                                     const cv::Mat& black, const cv::Mat& only,
                                     const cv::Mat& coord, const cv::Mat& footprint,
                                     const std::vector<float>& edge_distance,
                                     const NoiseModel& noise, const MotionOptions& options,
                                     cv::Mat& mask) {
  if (!sameShape(capture, white) || !sameShape(capture, black) || edge_distance.empty()) return 0;
  for (const cv::Mat* m : {&only, &coord, &footprint})
    if (m->size() != capture.size()) return 0;
  if (only.type() != CV_8UC1 || coord.type() != CV_32FC1 || footprint.type() != CV_32FC1) return 0;
  ensureMask(mask, capture.size());
  if (capture.depth() == CV_16U)
    return markBetweenEdges<std::uint16_t>(capture, white, black, only, coord, footprint,
                                           edge_distance, noise, options, mask);
  if (capture.depth() == CV_8U)
    return markBetweenEdges<std::uint8_t>(capture, white, black, only, coord, footprint,
                                          edge_distance, noise, options, mask);
  return 0;
}

std::size_t applyMotionMask(const cv::Mat& mask, DecodeResult& maps) {
  if (mask.empty()) return 0;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::size_t dropped = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (!m[x]) continue;
      bool was = false;
      if (!maps.mask.empty()) {
        was = maps.mask.at<std::uint8_t>(y, x) != 0;
        maps.mask.at<std::uint8_t>(y, x) = 0;
      }
      if (!maps.col.empty()) {
        was = was || std::isfinite(maps.col.at<float>(y, x));
        maps.col.at<float>(y, x) = kNaN;
      }
      if (!maps.row.empty()) maps.row.at<float>(y, x) = kNaN;
      if (!maps.confidence.empty()) maps.confidence.at<float>(y, x) = 0.f;
      if (was) ++dropped;
    }
  }
  return dropped;
}

std::string MotionCheck::summary() const {
  if (!checked) return "not checked (no references)";
  char noise_text[96];
  std::snprintf(noise_text, sizeof noise_text, " (noise %.2f levels at 0, %.2f at 100)",
                noise.sigma(0), noise.sigma(100));
  return "dropped " + thousands(dropped) + " of " + thousands(decoded) + " decoded pixels (" +
         thousands(flagged) + " changed during the set), " + thousands(dropped_later) +
         " more changed later" + noise_text;
}

}  // namespace procam::vision
