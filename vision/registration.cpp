#include "vision/registration.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "vision/device_pose.hpp"
#include "vision/finite_point.hpp"
#include "vision/icp_kdtree.hpp"
#include "vision/local_plane.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {
namespace {

std::expected<void, std::string> checkView(const CodedView& v, const char* name) {
  if (v.col.type() != CV_32F || v.row.type() != CV_32F || v.points.type() != CV_32FC3 ||
      v.col.size() != v.row.size() || v.col.size() != v.points.size() || v.col.empty())
    return std::unexpected(std::string("registration: camera ") + name +
                           " needs CV_32F col and row maps and a CV_32FC3 point map of one size");
  return {};
}

struct Cell {
  cv::Vec3d sum{0, 0, 0};
  int n = 0;
};

std::unordered_map<std::int64_t, Cell> binByCode(const CodedView& v, double cell) {
  std::unordered_map<std::int64_t, Cell> bins;
  for (int y = 0; y < v.col.rows; ++y)
    for (int x = 0; x < v.col.cols; ++x) {
      const float c = v.col.at<float>(y, x), r = v.row.at<float>(y, x);
      const cv::Vec3f& p = v.points.at<cv::Vec3f>(y, x);
      if (!std::isfinite(c) || !std::isfinite(r) || !isFinitePoint(p)) continue;
      const std::int64_t key = (std::int64_t(std::floor(r / cell)) << 32) ^
                               std::int64_t(std::uint32_t(std::floor(c / cell)));
      Cell& b = bins[key];
      b.sum += cv::Vec3d(p);
      ++b.n;
    }
  return bins;
}

double residual(const Pose& p, const PointPair& q) {
  return cv::norm(p.apply(q.a) - q.b);
}

}  // namespace

std::expected<std::vector<PointPair>, std::string> matchSharedCodes(const CodedView& a,
                                                                    const CodedView& b,
                                                                    double cell_px) {
  if (auto ok = checkView(a, "A"); !ok) return std::unexpected(ok.error());
  if (auto ok = checkView(b, "B"); !ok) return std::unexpected(ok.error());
  if (!(cell_px > 0)) return std::unexpected("registration: code cell size must be positive");
  const auto ba = binByCode(a, cell_px), bb = binByCode(b, cell_px);
  std::vector<std::pair<std::int64_t, PointPair>> keyed;
  for (const auto& [key, ca] : ba) {
    auto it = bb.find(key);
    if (it == bb.end()) continue;
    keyed.push_back({key, {ca.sum * (1.0 / ca.n), it->second.sum * (1.0 / it->second.n)}});
  }
  // Deterministic order (hash maps are not).
  std::sort(keyed.begin(), keyed.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<PointPair> out;
  out.reserve(keyed.size());
  for (auto& k : keyed) out.push_back(k.second);
  return out;
}

std::expected<RigidFit, std::string> ransacRigid(const std::vector<PointPair>& pairs,
                                                 const RansacOptions& o) {
  if (pairs.size() < std::max<std::size_t>(3, o.min_inliers))
    return std::unexpected("registration: " + std::to_string(pairs.size()) +
                           " shared code cells, expected at least " +
                           std::to_string(std::max<std::size_t>(3, o.min_inliers)) +
                           " (do the cameras see a common part of the projector's image?)");
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, pairs.size() - 1);
  std::size_t best_count = 0;
  Pose best;
  int needed = o.max_iterations;
  for (int it = 0; it < std::min(needed, o.max_iterations); ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    const cv::Vec3d e1 = pairs[j].a - pairs[i].a, e2 = pairs[k].a - pairs[i].a;
    // Well-spread samples only: a thin triangle gives a badly determined rotation.
    if (cv::norm(e1.cross(e2)) < 100.0 * o.inlier_mm * o.inlier_mm) continue;
    auto fit = rigidTransformFromPoints({pairs[i].a, pairs[j].a, pairs[k].a},
                                        {pairs[i].b, pairs[j].b, pairs[k].b});
    if (!fit) continue;
    std::size_t count = 0;
    for (const auto& q : pairs) count += residual(*fit, q) < o.inlier_mm;
    if (count > best_count) {
      best_count = count;
      best = *fit;
      const double w = double(count) / double(pairs.size());
      const double p3 = std::max(1e-12, 1.0 - w * w * w);
      needed = int(std::ceil(std::log(1.0 - o.confidence) / std::log(p3)));
    }
  }
  if (best_count < o.min_inliers)
    return std::unexpected("registration: at most " + std::to_string(best_count) + " of " +
                           std::to_string(pairs.size()) + " code correspondences agree within " +
                           std::to_string(o.inlier_mm) + " mm, expected at least " +
                           std::to_string(o.min_inliers) + ": no consistent rigid transform");
  // Refit on the inliers, twice (the refit can gather a few more).
  RigidFit r;
  r.a_to_b = best;
  for (int round = 0; round < 2; ++round) {
    std::vector<cv::Vec3d> A, B;
    r.inliers.clear();
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (residual(r.a_to_b, pairs[i]) < o.inlier_mm) {
        r.inliers.push_back(i);
        A.push_back(pairs[i].a);
        B.push_back(pairs[i].b);
      }
    auto fit = rigidTransformFromPoints(A, B);
    if (!fit) return std::unexpected("registration: " + fit.error());
    r.a_to_b = *fit;
  }
  double s2 = 0;
  for (std::size_t i : r.inliers) s2 += std::pow(residual(r.a_to_b, pairs[i]), 2);
  r.rms_mm = std::sqrt(s2 / double(r.inliers.size()));
  return r;
}

namespace {

PointCloud cloudWithNormals(const cv::Mat& points) {
  const LocalPlanes planes = fitLocalPlanes(points);
  PointCloud c;
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f& p = points.at<cv::Vec3f>(y, x);
      const cv::Vec3f& n = planes.normals.at<cv::Vec3f>(y, x);
      if (!isFinitePoint(p) || !isFinitePoint(n)) continue;
      c.points.push_back(p);
      c.normals.push_back(n);
    }
  return c;
}

}  // namespace

std::expected<Registration, std::string> registerFromCodes(const CodedView& a, const CodedView& b,
                                                           const std::optional<Pose>& approximate,
                                                           const RegistrationOptions& o) {
  try {
    auto pairs = matchSharedCodes(a, b, o.cell_px);
    if (!pairs) return std::unexpected(pairs.error());
    auto fit = ransacRigid(*pairs, o.ransac);
    if (!fit) return std::unexpected(fit.error());
    if (approximate) {
      const double drot = rotationDifferenceDeg(approximate->R, fit->a_to_b.R);
      const double dt = cv::norm(approximate->T - fit->a_to_b.T);
      if (drot > 10 || dt > 100)
        return std::unexpected("registration: the code fit is " + std::to_string(dt) + " mm and " +
                               std::to_string(drot) +
                               " degrees from the approximate pose, expected within 100 mm and "
                               "10 degrees: check the calibration or the code maps");
    }
    Registration r;
    r.code_pairs = pairs->size();
    r.code_inliers = fit->inliers.size();
    r.code_rms_mm = fit->rms_mm;
    const PointCloud ca = cloudWithNormals(a.points), cb = cloudWithNormals(b.points);
    // Cell averages are blurred at a cell's partial edges: start ICP tight, from the code fit.
    IcpOptions io = o.icp;
    io.max_distance_mm = std::min(io.max_distance_mm, 3.0 * o.ransac.inlier_mm);
    auto refined = icp(ca, cb, fit->a_to_b, io);
    if (!refined) return std::unexpected(refined.error());
    r.icp = *refined;
    r.a_to_b = refined->source_to_target;
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("registration: " + openCvRefusal(e));
  }
}

std::expected<Registration, std::string> registerClouds(const PointCloud& a, const PointCloud& b,
                                                        const Pose& initial,
                                                        const RegistrationOptions& o) {
  PointCloud target = b;
  if (o.icp.metric == IcpMetric::kPointToPlane && !target.hasNormals()) estimateNormals(target);
  auto refined = icp(a, target, initial, o.icp);
  if (!refined) return std::unexpected(refined.error());
  Registration r;
  r.icp = *refined;
  r.a_to_b = refined->source_to_target;
  return r;
}

double medianSpacing(const PointCloud& cloud) {
  if (cloud.points.size() < 2) return 0;
  const KdTree tree(cloud.points);
  std::vector<double> d;
  std::vector<int> nn;
  const std::size_t stride = std::max<std::size_t>(1, cloud.points.size() / 2000);
  for (std::size_t i = 0; i < cloud.points.size(); i += stride) {
    tree.knearest(cloud.points[i], 2, 1e30f, nn);
    if (nn.size() == 2) d.push_back(cv::norm(cloud.points[i] - cloud.points[std::size_t(nn[1])]));
  }
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::size_t mergeInto(PointCloud& model, const PointCloud& cloud, double fuse_mm) {
  if (fuse_mm <= 0) fuse_mm = 1.5 * medianSpacing(model.size() >= 2 ? model : cloud);
  const bool normals = model.hasNormals() && cloud.hasNormals();
  const bool refl = model.hasReflectance() && cloud.hasReflectance();
  const std::size_t original = model.points.size();
  std::vector<float> weight(original, 1.f);
  std::vector<cv::Vec3f> fused_sum(model.points.begin(), model.points.end());
  std::size_t fused = 0;
  {
    const KdTree tree(model.points);  // the original model only: new points never fuse together
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const int j = tree.nearest(cloud.points[i], float(fuse_mm));
      const bool agree =
          j >= 0 && (!normals || model.normals[std::size_t(j)].dot(cloud.normals[i]) > 0.707f);
      if (agree) {
        fused_sum[std::size_t(j)] += cloud.points[i];
        weight[std::size_t(j)] += 1.f;
        if (refl)
          model.reflectance[std::size_t(j)] +=
              (cloud.reflectance[i] - model.reflectance[std::size_t(j)]) / weight[std::size_t(j)];
        ++fused;
        continue;
      }
      model.points.push_back(cloud.points[i]);
      if (normals) model.normals.push_back(cloud.normals[i]);
      if (refl) model.reflectance.push_back(cloud.reflectance[i]);
    }
  }
  for (std::size_t j = 0; j < original; ++j) model.points[j] = fused_sum[j] / weight[j];
  if (!normals) model.normals.clear();
  if (!refl) model.reflectance.clear();
  return fused;
}

}  // namespace procam::vision
