#include "tests/render/light_path.hpp"

#include <cmath>
#include <limits>

namespace procam::render::test {

ViewerImage viewSurface(const RayCaster& caster, const PinholeView& eye,
                        const std::vector<ProjectorSetup>& projectors,
                        const std::vector<cv::Mat>& drive) {
  ViewerImage out;
  out.linear = cv::Mat(eye.size(), CV_64FC3, cv::Scalar::all(0));
  out.srgb = cv::Mat(eye.size(), CV_8UC3, cv::Scalar::all(0));
  out.covered = cv::Mat(eye.size(), CV_8U, cv::Scalar(0));
  const glm::dvec3 e = eye.centreInWorld();
  std::vector<glm::dvec3> centres;
  for (const auto& p : projectors) {
    const cv::Vec3d c = p.world_to_projector.centreOfTarget();
    centres.emplace_back(c[0], c[1], c[2]);
  }
  for (int v = 0; v < eye.height; ++v)
    for (int u = 0; u < eye.width; ++u) {
      const auto hit = caster.cast(e, rayThrough(eye, u, v));
      if (!hit) continue;
      cv::Vec3d light(0, 0, 0);
      bool lit = false;
      for (std::size_t i = 0; i < projectors.size(); ++i) {
        const ProjectorSetup& p = projectors[i];
        const cv::Vec3d X(hit->point.x, hit->point.y, hit->point.z);
        const cv::Vec3d Xp = p.world_to_projector.apply(X);
        if (Xp[2] <= 0) continue;
        const cv::Point2d px = p.model.project(Xp);  // through the lens distortion
        if (!(px.x >= -0.5 && px.y >= -0.5 && px.x <= p.model.size.width - 0.5 &&
              px.y <= p.model.size.height - 0.5))
          continue;
        if (!caster.visible(centres[i], hit->point)) continue;  // in the shadow of something
        lit = true;
        // A DMD pixel is a square of constant light: nearest pixel, not interpolation.
        const int x = std::clamp(static_cast<int>(std::lround(px.x)), 0, p.model.size.width - 1);
        const int y = std::clamp(static_cast<int>(std::lround(px.y)), 0, p.model.size.height - 1);
        const cv::Vec3b d = drive[i].at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c) light[c] += p.response.light(d[c] / 255.0f);
      }
      if (!lit) continue;
      out.covered.at<std::uint8_t>(v, u) = 255;
      out.linear.at<cv::Vec3d>(v, u) = light;
      for (int c = 0; c < 3; ++c)
        out.srgb.at<cv::Vec3b>(v, u)[c] =
            cv::saturate_cast<std::uint8_t>(255.0 * linearToSrgb(light[c]));
    }
  return out;
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, long* count) {
  CV_Assert(a.size() == b.size() && a.type() == b.type() && a.depth() == CV_8U);
  double sq = 0;
  long n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (mask.at<std::uint8_t>(y, x) == 0) continue;
      for (int c = 0; c < a.channels(); ++c) {
        const double d = double(a.ptr<std::uint8_t>(y)[x * a.channels() + c]) -
                         b.ptr<std::uint8_t>(y)[x * b.channels() + c];
        sq += d * d;
      }
      ++n;
    }
  if (count != nullptr) *count = n;
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double mse = sq / (double(n) * a.channels());
  return mse <= 0 ? std::numeric_limits<double>::infinity()
                  : 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace procam::render::test
