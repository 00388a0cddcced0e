#include "vision/simplify_deviation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace procam::vision {

namespace {
double pointSegmentDistance(const cv::Vec3d& p, const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d ab = b - a;
  const double l2 = ab.dot(ab);
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return cv::norm(p - (a + t * ab));
}
}  // namespace

double pointTriangleDistance(const cv::Vec3d& p, const cv::Vec3d& a, const cv::Vec3d& b,
                             const cv::Vec3d& c) {
  const cv::Vec3d ab = b - a, ac = c - a, ap = p - a;
  // Degenerate triangles (repeated or collinear points, which real maps do contain) would divide
  // by zero below: their distance is that of their edges.
  const double area2 = ab.cross(ac).dot(ab.cross(ac));
  if (!(area2 > 1e-12 * ab.dot(ab) * ac.dot(ac)) || area2 == 0)
    return std::min({pointSegmentDistance(p, a, b), pointSegmentDistance(p, b, c),
                     pointSegmentDistance(p, c, a)});
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return cv::norm(ap);
  const cv::Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return cv::norm(bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return cv::norm(p - (a + ab * (d1 / (d1 - d3))));
  const cv::Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cv::norm(cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return cv::norm(p - (a + ac * (d2 / (d2 - d6))));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return cv::norm(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const double denom = 1.0 / (va + vb + vc);
  const cv::Vec3d q = a + ab * (vb * denom) + ac * (vc * denom);
  return cv::norm(p - q);
}

void rasterTriangle(cv::Point a, cv::Point b, cv::Point c,
                    const std::function<void(int, int)>& fn) {
  // Integer edge functions: exact, so a grid point on a shared edge is inside both triangles.
  const long long area =
      (long long)(b.x - a.x) * (c.y - a.y) - (long long)(b.y - a.y) * (c.x - a.x);
  if (area == 0) return;
  if (area < 0) std::swap(b, c);
  const int x0 = std::min({a.x, b.x, c.x}), x1 = std::max({a.x, b.x, c.x});
  const int y0 = std::min({a.y, b.y, c.y}), y1 = std::max({a.y, b.y, c.y});
  auto edge = [](cv::Point p, cv::Point q, int x, int y) {
    return (long long)(q.x - p.x) * (y - p.y) - (long long)(q.y - p.y) * (x - p.x);
  };
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (edge(a, b, x, y) >= 0 && edge(b, c, x, y) >= 0 && edge(c, a, x, y) >= 0) fn(x, y);
}

DeviationReport measureDeviation(const cv::Mat& points, const TriangleMesh& mesh) {
  DeviationReport r;
  if (points.empty() || points.type() != CV_32FC3) return r;
  const float inf = std::numeric_limits<float>::infinity();
  r.per_pixel.create(points.size(), CV_32F);
  r.per_pixel.setTo(cv::Scalar::all(inf));
  const int w = points.cols;
  if (mesh.pixel.size() == mesh.vertices.size()) {
    for (const auto& f : mesh.faces) {
      cv::Point px[3];
      cv::Vec3d v[3];
      for (int k = 0; k < 3; ++k) {
        const int id = mesh.pixel[std::size_t(f[k])];
        px[k] = {id % w, id / w};
        v[k] = cv::Vec3d(mesh.vertices[std::size_t(f[k])]);
      }
      rasterTriangle(px[0], px[1], px[2], [&](int x, int y) {
        if (x < 0 || y < 0 || x >= points.cols || y >= points.rows) return;
        const cv::Vec3f& p = points.at<cv::Vec3f>(y, x);
        if (!std::isfinite(p[2])) return;
        float& d = r.per_pixel.at<float>(y, x);
        d = std::min(d, float(pointTriangleDistance(cv::Vec3d(p), v[0], v[1], v[2])));
      });
    }
  }
  double sum2 = 0;
  for (int y = 0; y < points.rows; ++y) {
    const auto* prow = points.ptr<cv::Vec3f>(y);
    auto* drow = r.per_pixel.ptr<float>(y);
    for (int x = 0; x < points.cols; ++x) {
      const bool valid =
          std::isfinite(prow[x][0]) && std::isfinite(prow[x][1]) && std::isfinite(prow[x][2]);
      if (valid) ++r.points;
      if (!valid || drow[x] == inf) {
        drow[x] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      ++r.covered;
      r.max_mm = std::max(r.max_mm, double(drow[x]));
      sum2 += double(drow[x]) * drow[x];
    }
  }
  r.rms_mm = r.covered ? std::sqrt(sum2 / double(r.covered)) : 0.0;
  return r;
}

cv::Mat deviationHeatMap(const cv::Mat& per_pixel, double epsilon_mm) {
  cv::Mat grey(per_pixel.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < per_pixel.rows; ++y)
    for (int x = 0; x < per_pixel.cols; ++x) {
      const float d = per_pixel.at<float>(y, x);
      if (std::isfinite(d)) grey.at<uchar>(y, x) = cv::saturate_cast<uchar>(255.0 * d / epsilon_mm);
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  for (int y = 0; y < per_pixel.rows; ++y)
    for (int x = 0; x < per_pixel.cols; ++x) {
      const float d = per_pixel.at<float>(y, x);
      if (!std::isfinite(d))
        colour.at<cv::Vec3b>(y, x) = {0, 0, 0};
      else if (d > epsilon_mm)
        colour.at<cv::Vec3b>(y, x) = {255, 255, 255};
    }
  return colour;
}

}  // namespace procam::vision
