#include "render/lens_warp.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace procam::render {

LensWarp LensWarp::make(const vision::CameraModel& m) {
  LensWarp w;
  if (!m.hasDistortion()) return w;
  w.identity = false;
  const int W = m.size.width, H = m.size.height;
  cv::Mat map(H, W, CV_32FC2);
  double overshoot = 0;
  for (int v = 0; v < H; ++v) {
    auto* row = map.ptr<cv::Vec2f>(v);
    for (int u = 0; u < W; ++u) {
      const cv::Vec3d r = m.ray(cv::Point2d(u, v));
      const double x = m.fx() * r[0] + m.cx(), y = m.fy() * r[1] + m.cy();
      row[u] = cv::Vec2f(static_cast<float>(x), static_cast<float>(y));
      if (std::isfinite(x) && std::isfinite(y))
        overshoot = std::max({overshoot, -x, -y, x - (W - 1), y - (H - 1)});
    }
  }
  // Two pixels beyond the furthest ray so bilinear sampling never reaches the canvas edge.
  w.margin_px = static_cast<int>(std::ceil(overshoot)) + 2;
  map += cv::Scalar(w.margin_px, w.margin_px);
  w.map = map;
  return w;
}

cv::Mat LensWarp::toDevice(const cv::Mat& ideal) const {
  if (identity) return ideal.clone();
  cv::Mat out;
  cv::remap(ideal, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar());
  return out;
}

}  // namespace procam::render
