#include "vision/calib_corner_lines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace procam::vision {
namespace {

constexpr double kNoCorner = std::numeric_limits<double>::quiet_NaN();

double bilinear(const cv::Mat& img, cv::Point2d p) {
  if (!(p.x >= 0 && p.y >= 0 && p.x <= img.cols - 1.001 && p.y <= img.rows - 1.001))
    return kNoCorner;
  const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
  const double fx = p.x - x, fy = p.y - y;
  const float* r0 = img.ptr<float>(y);
  const float* r1 = img.ptr<float>(y + 1);
  return (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
}

// Undistorted pixels (the camera's K applied to undistorted normalised coordinates) <-> the
// image's distorted pixels: in the undistorted ones the board's edges are straight.
struct Undistort {
  const CameraModel& cam;
  cv::Point2d toUndistorted(cv::Point2d px) const {
    const cv::Point2d n = cam.pixelToNormalized(px);
    return {cam.fx() * n.x + cam.cx(), cam.fy() * n.y + cam.cy()};
  }
  cv::Point2d toImage(cv::Point2d u) const {
    return cam.normalizedToPixel({(u.x - cam.cx()) / cam.fx(), (u.y - cam.cy()) / cam.fy()});
  }
};

struct Line {
  cv::Point2d p, d;  // a point and a unit direction
};

// Total least squares through points.
Line fitLine(const std::vector<cv::Point2d>& pts) {
  cv::Point2d c(0, 0);
  for (const auto& q : pts) c += q;
  c *= 1.0 / static_cast<double>(pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& q : pts) {
    const cv::Point2d r = q - c;
    sxx += r.x * r.x;
    sxy += r.x * r.y;
    syy += r.y * r.y;
  }
  const double a = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return {c, {std::cos(a), std::sin(a)}};
}

std::optional<cv::Point2d> intersect(const Line& a, const Line& b) {
  const double det = a.d.x * (-b.d.y) - a.d.y * (-b.d.x);
  if (std::abs(det) < 1e-9) return std::nullopt;
  const cv::Point2d r = b.p - a.p;
  const double t = (r.x * (-b.d.y) - r.y * (-b.d.x)) / det;
  return a.p + t * a.d;
}

// Where the edge crosses the profile across `base` along `n` (undistorted pixels), as an offset
// along n: the mid-level crossing nearest the base, from a profile at quarter-pixel steps.
struct Crossing {
  double offset;
  double polarity;  // +1: dark to light along n, -1: light to dark
};

std::optional<Crossing> edgeOffset(const cv::Mat& img, const Undistort& und, cv::Point2d base,
                                   cv::Point2d n, double half) {
  constexpr double kStep = 0.25;
  const int count = static_cast<int>(std::floor(half / kStep));
  if (count < 3) return std::nullopt;
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(2 * count + 1));
  for (int k = -count; k <= count; ++k) {
    const double s = bilinear(img, und.toImage(base + (k * kStep) * n));
    if (!std::isfinite(s)) return std::nullopt;
    v.push_back(s);
  }
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double mid = 0.5 * (*lo + *hi);
  // A real edge: enough contrast, dark on one end and light on the other.
  if (*hi - *lo < 12 || (v.front() - mid) * (v.back() - mid) >= 0) return std::nullopt;
  std::optional<double> best;
  for (std::size_t k = 0; k + 1 < v.size(); ++k) {
    const double a = v[k] - mid, b = v[k + 1] - mid;
    if (a * b > 0 || a == b) continue;
    const double o = (static_cast<double>(k) - count + a / (a - b)) * kStep;
    if (!best || std::abs(o) < std::abs(*best)) best = o;
  }
  if (!best) return std::nullopt;
  return Crossing{*best, v.back() > v.front() ? 1.0 : -1.0};
}

// Refits one grid line (corner positions in undistorted pixels, in order along the line) to the
// edge crossings along it. Returns nullopt when too few crossings were found.
std::optional<Line> refineLine(const cv::Mat& img, const Undistort& und,
                               const std::vector<cv::Point2d>& u) {
  const std::size_t m = u.size();
  const Line init = fitLine(u);
  const cv::Point2d n(-init.d.y, init.d.x);
  // The edge runs one square beyond the outer corners (the outer squares of the print).
  std::vector<cv::Point2d> ends;
  ends.push_back(2 * u[0] - u[1]);
  ends.insert(ends.end(), u.begin(), u.end());
  ends.push_back(2 * u[m - 1] - u[m - 2]);
  std::vector<double> ss, oo, pp;
  for (std::size_t i = 0; i + 1 < ends.size(); ++i) {
    const cv::Point2d a = ends[i], b = ends[i + 1];
    const double len = cv::norm(b - a);
    // Away from the corners (where the crossing edge bends the profile), every half pixel.
    const int samples = std::max(2, static_cast<int>(0.6 * len / 0.5));
    for (int k = 0; k < samples; ++k) {
      const double t = 0.2 + 0.6 * (k + 0.5) / samples;
      const cv::Point2d q = a + t * (b - a);
      const double s = (q - init.p).dot(init.d);
      const cv::Point2d base = init.p + s * init.d;
      if (auto o = edgeOffset(img, und, base, n, std::max(1.5, 0.3 * len))) {
        ss.push_back(s);
        oo.push_back(o->offset);
        pp.push_back(o->polarity);
      }
    }
  }
  // o = a + b s + c polarity by least squares, once more without the crossings far off the
  // first fit. The polarity term takes up any shift of the mid-level crossing toward the dark or
  // the light side (a saturated white, blur, a non-linear response): it flips sign with the
  // squares' order along the edge, so the line itself stays between the two.
  std::vector<char> keep(ss.size(), 1);
  double fa = 0, fb = 0;
  for (int pass = 0; pass < 2; ++pass) {
    cv::Matx33d A = cv::Matx33d::zeros();
    cv::Vec3d rhs(0, 0, 0);
    int used = 0;
    bool both = false;
    for (std::size_t i = 0; i < ss.size(); ++i) {
      if (!keep[i]) continue;
      const cv::Vec3d row(1, ss[i], pp[i]);
      A += row * row.t();
      rhs += oo[i] * row;
      ++used;
      both = both || pp[i] != pp[0];
    }
    if (used < 10) return std::nullopt;
    cv::Vec3d x;
    if (both) {
      if (!cv::solve(A, rhs, x, cv::DECOMP_CHOLESKY)) return std::nullopt;
    } else {  // one polarity only: a plain line
      const cv::Matx22d A2(A(0, 0), A(0, 1), A(1, 0), A(1, 1));
      cv::Vec2d x2;
      if (!cv::solve(A2, cv::Vec2d(rhs[0], rhs[1]), x2, cv::DECOMP_CHOLESKY)) return std::nullopt;
      x = {x2[0], x2[1], 0};
    }
    fa = x[0];
    fb = x[1];
    auto residual = [&](std::size_t i) { return std::abs(oo[i] - fa - fb * ss[i] - x[2] * pp[i]); };
    std::vector<double> res;
    for (std::size_t i = 0; i < ss.size(); ++i)
      if (keep[i]) res.push_back(residual(i));
    std::nth_element(res.begin(), res.begin() + static_cast<long>(res.size() / 2), res.end());
    const double limit = std::max(0.25, 3 * 1.4826 * res[res.size() / 2]);
    for (std::size_t i = 0; i < ss.size(); ++i) keep[i] = residual(i) <= limit;
  }
  const cv::Point2d d = init.d + fb * n;
  return Line{init.p + fa * n, d * (1.0 / cv::norm(d))};
}

}  // namespace

std::vector<cv::Point2f> refineCornersAlongLines(const BoardSpec& board, const cv::Mat& grey,
                                                 const CameraModel& camera,
                                                 const std::vector<cv::Point2f>& corners) {
  const int w = board.inner.width, h = board.inner.height;
  if (w < 2 || h < 2 || corners.size() != static_cast<std::size_t>(w * h) || grey.empty())
    return corners;
  cv::Mat img;
  grey.convertTo(img, CV_32F);
  const Undistort und{camera};
  std::vector<cv::Point2d> u;
  for (const auto& c : corners) u.push_back(und.toUndistorted({c.x, c.y}));
  std::vector<std::optional<Line>> rows(static_cast<std::size_t>(h)),
      cols(static_cast<std::size_t>(w));
  for (int r = 0; r < h; ++r) {
    std::vector<cv::Point2d> pts(u.begin() + r * w, u.begin() + (r + 1) * w);
    rows[static_cast<std::size_t>(r)] = refineLine(img, und, pts);
  }
  for (int k = 0; k < w; ++k) {
    std::vector<cv::Point2d> pts;
    for (int r = 0; r < h; ++r) pts.push_back(u[static_cast<std::size_t>(r * w + k)]);
    cols[static_cast<std::size_t>(k)] = refineLine(img, und, pts);
  }
  std::vector<cv::Point2f> out = corners;
  for (int r = 0; r < h; ++r)
    for (int k = 0; k < w; ++k) {
      const auto& a = rows[static_cast<std::size_t>(r)];
      const auto& b = cols[static_cast<std::size_t>(k)];
      if (!a || !b) continue;
      const auto x = intersect(*a, *b);
      if (!x) continue;
      const cv::Point2d px = und.toImage(*x);
      // A corner moved this far found some other edge (the detector is rarely a pixel off).
      const std::size_t i = static_cast<std::size_t>(r * w + k);
      if (cv::norm(px - cv::Point2d(corners[i].x, corners[i].y)) > 2.5) continue;
      out[i] = cv::Point2f(static_cast<float>(px.x), static_cast<float>(px.y));
    }
  return out;
}

}  // namespace procam::vision
