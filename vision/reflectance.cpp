#include "vision/reflectance.hpp"
#include "vision/opencv_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace procam::vision {

std::expected<cv::Mat, std::string> reflectanceFromFrames(const cv::Mat& black,
                                                          const cv::Mat& white,
                                                          const CameraResponse& response,
                                                          double min_contrast) {
  if (black.empty() || white.empty() || black.size() != white.size() || black.channels() != 1 ||
      white.channels() != 1)
    return std::unexpected(
        "reflectance: black and white frames must be single-channel, "
        "non-empty, of one size");
  try {
    const cv::Mat lb = response.linearize(black), lw = response.linearize(white);
    cv::Mat out = lw - lb;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    int valid = 0;
    for (int y = 0; y < out.rows; ++y)
      for (int x = 0; x < out.cols; ++x) {
        float& v = out.at<float>(y, x);
        if (!(v >= min_contrast))
          v = nan;
        else
          ++valid;
      }
    if (valid == 0)
      return std::unexpected("reflectance: white and black frames differ nowhere by more than " +
                             std::to_string(min_contrast) + " of full scale (projector off?)");
    return out;
  } catch (const cv::Exception& e) {
    return std::unexpected("reflectance: " + openCvRefusal(e));
  }
}

std::expected<cv::Mat, std::string> albedoMap(const cv::Mat& refl, const cv::Mat& points,
                                              const cv::Mat& normals, const cv::Vec3d& proj,
                                              const AlbedoOptions& o) {
  if (refl.type() != CV_32F || points.type() != CV_32FC3 || normals.type() != CV_32FC3 ||
      refl.size() != points.size() || refl.size() != normals.size() || refl.empty())
    return std::unexpected(
        "albedo: needs CV_32F reflectance and CV_32FC3 point and normal maps "
        "of one size");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(refl.size(), CV_32F, cv::Scalar(nan));
  std::vector<float> values;
  for (int y = 0; y < refl.rows; ++y)
    for (int x = 0; x < refl.cols; ++x) {
      const float r = refl.at<float>(y, x);
      const cv::Vec3d p(points.at<cv::Vec3f>(y, x)), n(normals.at<cv::Vec3f>(y, x));
      if (!std::isfinite(r) || !std::isfinite(p[2]) || !std::isfinite(n[2])) continue;
      const cv::Vec3d toProj = proj - p;
      const double d2 = toProj.dot(toProj);
      const double c = std::abs(n.dot(toProj)) / std::sqrt(d2);
      if (c < o.min_cos) continue;
      const float a = float(r * d2 / c);
      out.at<float>(y, x) = a;
      values.push_back(a);
    }
  if (values.empty())
    return std::unexpected("albedo: no pixel has reflectance, a point and a normal");
  double scale = o.white_reference;
  if (!(scale > 0)) {
    const std::size_t k =
        std::min(values.size() - 1, std::size_t(o.normalise_percentile * double(values.size())));
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    scale = values[k];
  }
  if (!(scale > 0)) return std::unexpected("albedo: the normalising value is not positive");
  out *= 1.0 / scale;
  return out;
}

void attachReflectance(const std::vector<cv::Vec3f>& vertices, const cv::Mat& albedo,
                       const CameraModel& camera, const Pose& m2c, std::vector<float>& out,
                       const cv::Mat& points, double visibility_mm) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.assign(vertices.size(), nan);
  if (albedo.type() != CV_32F || albedo.empty()) return;
  const bool check = points.type() == CV_32FC3 && points.size() == albedo.size();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const cv::Vec3d X = m2c.apply(cv::Vec3d(vertices[i]));
    const cv::Point2d px = camera.project(X);
    if (!(px.x >= 0 && px.y >= 0 && px.x <= albedo.cols - 1 && px.y <= albedo.rows - 1)) continue;
    const int x0 = std::min(albedo.cols - 2, int(px.x)), y0 = std::min(albedo.rows - 2, int(px.y));
    const double fx = px.x - x0, fy = px.y - y0;
    if (check) {
      const cv::Vec3f& seen = points.at<cv::Vec3f>(int(std::lround(px.y)), int(std::lround(px.x)));
      if (!std::isfinite(seen[2]) || std::abs(cv::norm(seen) - cv::norm(X)) > visibility_mm)
        continue;
    }
    // Bilinear over the valid neighbours only (edges of shadows are NaN).
    double s = 0, w = 0;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const float a = albedo.at<float>(y0 + dy, x0 + dx);
        const double k = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
        if (std::isfinite(a) && k > 0) s += k * a, w += k;
      }
    if (w > 1e-6) out[i] = float(s / w);
  }
}

}  // namespace procam::vision
