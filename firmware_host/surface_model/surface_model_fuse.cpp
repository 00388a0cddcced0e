#include "firmware_host/surface_model/surface_model_fuse.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vision/finite_point.hpp"

namespace procam::unit::detail {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kMaxPairs = 32;

struct Candidate {
  cv::Vec3f p;
  float z = 0;
  double var = 0;  // of z, mm^2 (0: unweighted pair)
};

// One pixel. The points are grouped by agreement; the group that most projectors agree with is
// taken (ties: the more precise one), and averaged with each point weighted by the inverse
// variance of its depth. Projectors that disagree beyond their noise measured different things:
// a decode gone wrong, or an office that changed between their scans (a person walking through
// one projector's sequence leaves that person at pixels where another projector saw the floor).
// Precision cannot say which is right (a nearer surface is usually measured more precisely), only
// the count of independent projectors can: so a pixel where two groups are equally many is left
// out rather than guessed.
cv::Vec3f fuseOne(std::span<const PairPoints> pairs, std::size_t i, const FuseLimits& limits) {
  std::array<Candidate, kMaxPairs> c;
  std::size_t n = 0;
  for (const PairPoints& pp : pairs) {
    if (n == kMaxPairs) break;
    const cv::Vec3f p = pp.points->ptr<cv::Vec3f>(0)[i];
    if (!vision::isFinitePoint(p) || p[2] <= 0) continue;
    if (pp.gap && !pp.gap->empty()) {
      const float g = pp.gap->ptr<float>(0)[i];
      if (!(g <= limits.max_gap_mm)) continue;
    }
    const double s = depthSigmaMm(p, pp, limits.code_sigma_px);
    if (!std::isfinite(s)) continue;  // parallel rays: no depth from this pair
    c[n++] = {p, p[2], s * s};
  }
  if (n == 0) return {kNaN, kNaN, kNaN};
  if (n == 1) return c[0].p;
  // Unweighted pairs (no focal length) weigh as much as the most precise weighted one.
  double min_var = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k)
    if (c[k].var > 0) min_var = std::min(min_var, c[k].var);
  if (!std::isfinite(min_var)) min_var = 1.0;
  for (std::size_t k = 0; k < n; ++k)
    if (!(c[k].var > 0)) c[k].var = min_var;
  auto agree = [&](std::size_t a, std::size_t b) {
    const double d = std::abs(double(c[a].z) - double(c[b].z));
    return d <= std::max(limits.tolerance_mm, limits.agree_sigmas * std::sqrt(c[a].var + c[b].var));
  };
  // Votes and weight of the group around each point.
  std::array<int, kMaxPairs> votes{};
  std::array<double, kMaxPairs> weight{};
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (agree(a, b)) ++votes[a], weight[a] += 1.0 / c[b].var;
  std::size_t best = 0;
  for (std::size_t a = 1; a < n; ++a)
    if (votes[a] > votes[best] || (votes[a] == votes[best] && weight[a] > weight[best])) best = a;
  std::array<char, kMaxPairs> in{};
  for (std::size_t b = 0; b < n; ++b) in[b] = agree(best, b) ? 1 : 0;
  // The largest group among the points left out: as many as those taken is a contradiction.
  int rival = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (in[a]) continue;
    int v = 0;
    for (std::size_t b = 0; b < n; ++b) v += !in[b] && agree(a, b);
    rival = std::max(rival, v);
  }
  int taken = 0;
  double sum_w = 0;
  cv::Vec3d sum(0, 0, 0);
  for (std::size_t b = 0; b < n; ++b)
    if (in[b]) {
      const double w = 1.0 / c[b].var;
      sum += w * cv::Vec3d(c[b].p);
      sum_w += w;
      ++taken;
    }
  if (rival >= taken) return {kNaN, kNaN, kNaN};
  return cv::Vec3f(sum * (1.0 / sum_w));
}

}  // namespace

double depthSigmaMm(const cv::Vec3f& p, const PairPoints& pair, double code_sigma_px) {
  if (!(pair.projector_focal_px > 0)) return 0;
  const cv::Vec3d X(p);
  const cv::Vec3d v = X - pair.projector_centre;
  const double dx = cv::norm(X), dv = cv::norm(v);
  if (!(dx > 0) || !(dv > 0)) return std::numeric_limits<double>::infinity();
  const double sin_angle = cv::norm(X.cross(v)) / (dx * dv);
  if (!(sin_angle > 1e-6)) return std::numeric_limits<double>::infinity();
  const double along_ray = dv * (code_sigma_px / pair.projector_focal_px) / sin_angle;
  return along_ray * X[2] / dx;
}

void fusePixels(std::span<const PairPoints> pairs, const vision::Pose& camera_to_world,
                std::span<const std::int32_t> pixels, const FuseLimits& limits, cv::Mat& cam_points,
                cv::Mat& world_points) {
  auto* cp = cam_points.ptr<cv::Vec3f>(0);
  auto* wp = world_points.ptr<cv::Vec3f>(0);
  auto one = [&](std::size_t i) {
    const cv::Vec3f p = fuseOne(pairs, i, limits);
    cp[i] = p;
    wp[i] = vision::isFinitePoint(p) ? cv::Vec3f(camera_to_world.apply(cv::Vec3d(p))) : p;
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
    if (!vision::isFinitePoint(w[i])) continue;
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
      if (!vision::isFinitePoint(q)) continue;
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
      if (!vision::isFinitePoint(p)) continue;
      std::size_t n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          const cv::Vec3f q = cam_points.at<cv::Vec3f>(v, u);
          if (vision::isFinitePoint(q) && std::abs(q[2] - p[2]) <= tolerance_mm) z[n++] = q[2];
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
