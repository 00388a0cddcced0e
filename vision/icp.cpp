#include "vision/icp.hpp"

#include <algorithm>
#include <cmath>

#include "vision/device_pose.hpp"
#include "vision/icp_kdtree.hpp"
#include "vision/local_plane.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

void estimateNormals(PointCloud& cloud, int k, const cv::Vec3f& viewpoint) {
  const KdTree tree(cloud.points);
  cloud.normals.assign(cloud.points.size(), cv::Vec3f(0, 0, 0));
  std::vector<int> nn;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    tree.knearest(cloud.points[i], k, 1e30f, nn);
    if (nn.size() < 3) continue;
    cv::Vec3d m(0, 0, 0);
    for (int j : nn) m += cv::Vec3d(cloud.points[std::size_t(j)]);
    m *= 1.0 / double(nn.size());
    cv::Matx33d C = cv::Matx33d::zeros();
    for (int j : nn) {
      const cv::Vec3d d = cv::Vec3d(cloud.points[std::size_t(j)]) - m;
      C += d * d.t();
    }
    cv::Vec3d ev, n;
    symmetricEigen3(C, ev, n);
    if (cv::Vec3d(viewpoint - cloud.points[i]).dot(n) < 0) n = -n;
    cloud.normals[i] = cv::Vec3f(n);
  }
}

std::expected<IcpResult, std::string> icp(const PointCloud& source, const PointCloud& target,
                                          const Pose& initial, const IcpOptions& o) {
  if (source.points.size() < 6 || target.points.size() < 6)
    return std::unexpected("icp: " + std::to_string(source.points.size()) + " source and " +
                           std::to_string(target.points.size()) +
                           " target points, expected at least 6 each");
  const bool plane = o.metric == IcpMetric::kPointToPlane;
  if (plane && !target.hasNormals())
    return std::unexpected("icp: point-to-plane needs target normals (estimateNormals)");
  try {
    const KdTree tree(target.points);
    const std::size_t stride = std::max<std::size_t>(
        1, source.points.size() / std::max<std::size_t>(1, o.max_source_points));
    std::vector<cv::Vec3f> src;
    for (std::size_t i = 0; i < source.points.size(); i += stride) src.push_back(source.points[i]);

    IcpResult r;
    r.source_to_target = initial;
    double gate = o.max_distance_mm;
    std::vector<cv::Vec3d> pa, pb;
    std::vector<cv::Vec3d> nb;
    for (r.iterations = 1; r.iterations <= o.max_iterations; ++r.iterations) {
      pa.clear();
      pb.clear();
      nb.clear();
      const cv::Matx33f R(r.source_to_target.R);
      const cv::Vec3f T(r.source_to_target.T);
      double sum2 = 0, psum2 = 0;
      for (const cv::Vec3f& s : src) {
        const cv::Vec3f p = R * s + T;
        float dd = 0;
        const int j = tree.nearest(p, float(gate), &dd);
        if (j < 0) continue;
        pa.emplace_back(p);
        pb.emplace_back(target.points[std::size_t(j)]);
        sum2 += dd;
        if (plane) {
          nb.emplace_back(target.normals[std::size_t(j)]);
          const double e = nb.back().dot(pa.back() - pb.back());
          psum2 += e * e;
        }
      }
      r.pairs = pa.size();
      r.overlap = double(pa.size()) / double(src.size());
      if (pa.size() < 6 || r.overlap < o.min_overlap)
        return std::unexpected("icp: only " + std::to_string(pa.size()) + " of " +
                               std::to_string(src.size()) + " source points within " +
                               std::to_string(gate) +
                               " mm of the target: the clouds do not overlap from this start "
                               "(expected at least " +
                               std::to_string(int(o.min_overlap * 100)) + "%)");
      r.rms_mm = std::sqrt(sum2 / double(pa.size()));
      r.plane_rms_mm = plane ? std::sqrt(psum2 / double(pa.size())) : 0.0;
      Pose step;
      if (plane) {
        cv::Matx66d A = cv::Matx66d::zeros();
        cv::Vec6d b(0, 0, 0, 0, 0, 0);
        for (std::size_t i = 0; i < pa.size(); ++i) {
          const cv::Vec3d c = pa[i].cross(nb[i]);
          const cv::Vec6d J(c[0], c[1], c[2], nb[i][0], nb[i][1], nb[i][2]);
          const double e = nb[i].dot(pa[i] - pb[i]);
          A += J * J.t();
          b -= J * e;
        }
        cv::Vec6d x;
        if (!cv::solve(A, b, x, cv::DECOMP_CHOLESKY))
          return std::unexpected(
              "icp: the overlap is geometrically degenerate (one plane or a cylinder): the "
              "transform is not determined");
        step = Pose::fromRodrigues({x[0], x[1], x[2]}, {x[3], x[4], x[5]});
      } else {
        auto fit = rigidTransformFromPoints(pa, pb);
        if (!fit) return std::unexpected("icp: " + fit.error());
        step = *fit;
      }
      r.source_to_target = r.source_to_target.then(step);
      gate = std::clamp(3.0 * r.rms_mm, o.min_distance_mm, gate);
      const double dr = cv::norm(step.rodrigues()), dt = cv::norm(step.T);
      if (dr < o.converged_rotation_rad && dt < o.converged_translation_mm) {
        r.converged = true;
        break;
      }
    }
    r.iterations = std::min(r.iterations, o.max_iterations);
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("icp: " + openCvRefusal(e));
  }
}

}  // namespace procam::vision
