#include "firmware_host/unit/surface_model_fuse.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace procam::unit::detail {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kMaxPairs = 32;

bool finite(const cv::Vec3f& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// One pixel: the points of the pairs that agree with their median depth, averaged.
cv::Vec3f fuseOne(std::span<const PairPoints> pairs, std::size_t i, const FuseLimits& limits) {
  std::array<cv::Vec3f, kMaxPairs> pts;
  std::array<float, kMaxPairs> z;
  std::size_t n = 0;
  for (const PairPoints& pp : pairs) {
    if (n == kMaxPairs) break;
    const cv::Vec3f p = pp.points->ptr<cv::Vec3f>(0)[i];
    if (!finite(p) || p[2] <= 0) continue;
    if (pp.gap && !pp.gap->empty()) {
      const float g = pp.gap->ptr<float>(0)[i];
      if (!(g <= limits.max_gap_mm)) continue;
    }
    pts[n] = p;
    z[n] = p[2];
    ++n;
  }
  if (n == 0) return {kNaN, kNaN, kNaN};
  std::array<float, kMaxPairs> sorted = z;
  std::sort(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n));
  // Lower median for even counts: with two disagreeing projectors the nearer one is kept, the
  // safer choice for a display surface (the far one is usually a reflection or a decoding error).
  const float median = sorted[(n - 1) / 2];
  cv::Vec3d sum(0, 0, 0);
  int used = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(z[k] - median) <= limits.tolerance_mm) {
      sum += cv::Vec3d(pts[k]);
      ++used;
    }
  sum *= 1.0 / used;
  return cv::Vec3f(sum);
}

}  // namespace

void fusePixels(std::span<const PairPoints> pairs, const vision::Pose& camera_to_world,
                std::span<const std::int32_t> pixels, const FuseLimits& limits, cv::Mat& cam_points,
                cv::Mat& world_points) {
  auto* cp = cam_points.ptr<cv::Vec3f>(0);
  auto* wp = world_points.ptr<cv::Vec3f>(0);
  auto one = [&](std::size_t i) {
    const cv::Vec3f p = fuseOne(pairs, i, limits);
    cp[i] = p;
    wp[i] = finite(p) ? cv::Vec3f(camera_to_world.apply(cv::Vec3d(p))) : p;
  };
  if (pixels.empty()) {
    const std::size_t total = cam_points.total();
    for (std::size_t i = 0; i < total; ++i) one(i);
  } else {
    for (std::int32_t i : pixels) one(static_cast<std::size_t>(i));
  }
}

cv::Mat ownedPoints(int camera, const UnitCalibration& calibration,
                    const std::vector<cv::Mat>& world_points, const cv::Mat& cam_points,
                    double tolerance_mm) {
  cv::Mat out = cam_points.clone();
  if (camera == 0) return out;
  const auto& world = world_points[static_cast<std::size_t>(camera)];
  auto* o = out.ptr<cv::Vec3f>(0);
  const auto* w = world.ptr<cv::Vec3f>(0);
  const double tol2 = tolerance_mm * tolerance_mm;
  for (std::size_t i = 0; i < out.total(); ++i) {
    if (!finite(w[i])) continue;
    const cv::Vec3d X(w[i]);
    for (int e = 0; e < camera; ++e) {
      const auto& dev = calibration.cameras[static_cast<std::size_t>(e)];
      const cv::Mat& other = world_points[static_cast<std::size_t>(e)];
      if (other.empty()) continue;
      const cv::Point2d px = dev.model.project(dev.world_to_device.apply(X));
      if (!std::isfinite(px.x) || !std::isfinite(px.y)) continue;
      const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
      if (u < 0 || v < 0 || u >= other.cols || v >= other.rows) continue;
      const cv::Vec3f q = other.at<cv::Vec3f>(v, u);
      if (!finite(q)) continue;
      const cv::Vec3d d = cv::Vec3d(q) - X;
      if (d.dot(d) <= tol2) {
        o[i] = {kNaN, kNaN, kNaN};
        break;
      }
    }
  }
  return out;
}

cv::Mat medianAlongRays(const cv::Mat& cam_points, double tolerance_mm) {
  cv::Mat out = cam_points.clone();
  const int w = cam_points.cols, h = cam_points.rows;
  std::array<float, 9> z;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec3f p = cam_points.at<cv::Vec3f>(y, x);
      if (!finite(p)) continue;
      std::size_t n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          const cv::Vec3f q = cam_points.at<cv::Vec3f>(v, u);
          if (finite(q) && std::abs(q[2] - p[2]) <= tolerance_mm) z[n++] = q[2];
        }
      if (n < 3) continue;  // too few neighbours on this surface to judge the point by
      std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n / 2),
                       z.begin() + static_cast<std::ptrdiff_t>(n));
      out.at<cv::Vec3f>(y, x) = p * (z[n / 2] / p[2]);
    }
  return out;
}

// True when some valid point has a valid right or lower neighbour: a map without one has no
// triangle to give (a camera left with scattered points after an update, say).
bool hasAdjacentPoints(const cv::Mat& points) {
  auto valid = [&](int y, int x) { return std::isfinite(points.at<cv::Vec3f>(y, x)[2]); };
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x)
      if (valid(y, x) &&
          ((x + 1 < points.cols && valid(y, x + 1)) || (y + 1 < points.rows && valid(y + 1, x))))
        return true;
  return false;
}

std::expected<vision::TriangleMesh, std::string> meshCameras(
    const UnitCalibration& calibration, const std::vector<cv::Mat>& world_points,
    const std::vector<cv::Mat>& cam_points, double overlap_tolerance_mm,
    const vision::SimplifyOptions& simplify, std::vector<vision::SimplifyStats>& stats) {
  vision::TriangleMesh all;
  stats.assign(cam_points.size(), {});
  for (std::size_t c = 0; c < cam_points.size(); ++c) {
    if (cam_points[c].empty()) continue;
    const cv::Mat owned = ownedPoints(static_cast<int>(c), calibration, world_points, cam_points[c],
                                      overlap_tolerance_mm);
    if (vision::cloudFromPointMap(owned).size() < 4) continue;  // nothing this camera adds
    // 10 mm: four sigma of the noisiest wall's depth noise, well under the depth steps between
    // surfaces (the board stands 12 mm proud of nothing: its edges are steps of 10s of mm).
    const cv::Mat filtered = medianAlongRays(owned, 10.0);
    // A camera left with a few scattered points (its pairs' last sets mostly invalid) adds
    // nothing: the local planes the simplifier fits need neighbourhoods.
    if (!hasAdjacentPoints(filtered) || vision::cloudFromPointMap(filtered).size() < 200) continue;
    auto simplified = vision::simplifyPointMap(filtered, simplify);
    if (!simplified)
      return std::unexpected("mesh of camera " + calibration.cameras[c].name + ": " +
                             simplified.error());
    stats[c] = simplified->stats;
    const vision::Pose to_world = calibration.cameras[c].world_to_device.inverse();
    const int base = static_cast<int>(all.vertices.size());
    for (const cv::Vec3f& v : simplified->mesh.vertices)
      all.vertices.emplace_back(to_world.apply(cv::Vec3d(v)));
    for (const cv::Vec3i& f : simplified->mesh.faces)
      all.faces.emplace_back(f[0] + base, f[1] + base, f[2] + base);
  }
  return all;
}

}  // namespace procam::unit::detail
