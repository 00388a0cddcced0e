#include "firmware_host/ground_truth/viewer_metrics.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace procam::unit {
namespace {

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The light threshold: a fraction of the 99th percentile of `lit` (CV_32F).
double lightThreshold(const cv::Mat& lit, double fraction) {
  std::vector<float> v;
  v.reserve(lit.total());
  for (int y = 0; y < lit.rows; ++y)
    for (int x = 0; x < lit.cols; ++x)
      if (lit.at<float>(y, x) > 0) v.push_back(lit.at<float>(y, x));
  return fraction * percentile(std::move(v), 0.99);
}

double srgbEncode(double l) {
  l = std::max(l, 0.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
double srgbDecode(double e) {
  return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

}  // namespace

hw::sim::EyeView simEye(const render::PinholeView& view) {
  hw::sim::EyeView eye;
  eye.model.K = cv::Matx33d(view.fx, 0, view.cx, 0, view.fy, view.cy, 0, 0, 1);
  eye.model.size = view.size();
  eye.world_to_eye = render::poseOf(view);
  return eye;
}

std::expected<cv::Mat, std::string> viewFrame(hw::sim::LightTransport& light,
                                              const std::vector<cv::Mat>& packed,
                                              const hw::sim::EyeView& eye, std::int64_t frame) {
  if (static_cast<int>(packed.size()) != light.world().projectorCount())
    return std::unexpected("viewer: " + std::to_string(packed.size()) +
                           " packed frames, expected one per projector (" +
                           std::to_string(light.world().projectorCount()) + ")");
  for (int j = 0; j < light.world().projectorCount(); ++j)
    if (auto ok = light.show(j, frame, packed[static_cast<std::size_t>(j)]); !ok)
      return std::unexpected("viewer: projector " + std::to_string(j) + ": " + ok.error());
  const auto& clock = light.world().clock();
  const sched::TimePoint mid =
      clock.frameStart(frame) + (clock.frameStart(frame + 1) - clock.frameStart(frame)) / 2;
  return light.eyeImage(eye, mid);
}

cv::Mat displaySurfacePixels(const hw::sim::OfficeWorld& world, const hw::sim::EyeView& eye) {
  const hw::sim::Scene& scene = world.scene();
  std::vector<bool> walks(static_cast<std::size_t>(scene.objectCount()), false);
  for (int o = 0; o < scene.objectCount(); ++o)
    for (const auto& spec : world.installation().objects)
      if (spec.name == scene.objectName(o) && !spec.path.waypoints.empty())
        walks[static_cast<std::size_t>(o)] = true;
  const cv::Vec3d centre = eye.position_mm();
  const cv::Matx33d Rt = eye.world_to_eye.R.t();
  cv::Mat out(eye.model.size, CV_8U, cv::Scalar(0));
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const cv::Point2d n = eye.model.pixelToNormalized({double(x), double(y)});
      cv::Vec3d dir = Rt * cv::Vec3d(n.x, n.y, 1.0);
      dir /= cv::norm(dir);
      const auto hit = scene.cast({centre, dir});
      if (!hit) continue;
      const int o = scene.objectOfSurface(hit->surface);
      if (o >= 0 && !walks[static_cast<std::size_t>(o)]) out.at<std::uint8_t>(y, x) = 255;
    }
  return out;
}

cv::Mat coveredPixels(const cv::Mat& white, const cv::Mat& black, const CoverageOptions& o,
                      const cv::Mat& also) {
  const cv::Mat lit = white - black;
  cv::Mat mask = lit >= lightThreshold(lit, o.min_light_fraction);
  if (!also.empty()) mask &= also;
  if (o.erode_px > 0)
    cv::erode(mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT, {2 * o.erode_px + 1, 2 * o.erode_px + 1}),
              {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return mask;
}

cv::Mat viewerLinear(const cv::Mat& content, const cv::Mat& white, const cv::Mat& black) {
  cv::Mat out(content.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const float lit = white.at<float>(y, x) - black.at<float>(y, x);
      if (lit > 0)
        out.at<float>(y, x) = std::max(0.0f, content.at<float>(y, x) - black.at<float>(y, x)) / lit;
    }
  return out;
}

cv::Mat desiredLinear(const cv::Mat& desired_bgr) {
  cv::Mat out(desired_bgr.size(), CV_32F);
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = static_cast<float>(srgbDecode(i / 255.0));
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const cv::Vec3b p = desired_bgr.at<cv::Vec3b>(y, x);
      out.at<float>(y, x) = (lut[p[0]] + lut[p[1]] + lut[p[2]]) / 3.0f;
    }
  return out;
}

cv::Mat greyLevels(const cv::Mat& linear) {
  cv::Mat out(linear.size(), CV_32F);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      out.at<float>(y, x) = static_cast<float>(255.0 * srgbEncode(linear.at<float>(y, x)));
  return out;
}

PsnrFigures psnr(const cv::Mat& levels, const cv::Mat& reference, const cv::Mat& mask) {
  PsnrFigures f;
  double se = 0, ae = 0;
  for (int y = 0; y < levels.rows; ++y)
    for (int x = 0; x < levels.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      const double e = levels.at<float>(y, x) - reference.at<float>(y, x);
      se += e * e;
      ae += std::abs(e);
      ++f.pixels;
    }
  if (f.pixels == 0) return f;
  const double mse = se / static_cast<double>(f.pixels);
  f.rms_levels = std::sqrt(mse);
  f.mean_abs_levels = ae / static_cast<double>(f.pixels);
  f.psnr_db = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
  return f;
}

GainOffset fitGainOffset(const cv::Mat& raw, const cv::Mat& desired, const cv::Mat& mask) {
  // The normal equations of d = g r + o.
  double n = 0, sr = 0, sd = 0, srr = 0, srd = 0;
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      const double r = raw.at<float>(y, x), d = desired.at<float>(y, x);
      n += 1, sr += r, sd += d, srr += r * r, srd += r * d;
    }
  GainOffset fit;
  const double det = n * srr - sr * sr;
  if (n < 2 || det <= 0) return fit;
  fit.gain = (n * srd - sr * sd) / det;
  fit.offset = (sd - fit.gain * sr) / n;
  return fit;
}

cv::Mat applyGainOffset(const cv::Mat& raw, const GainOffset& fit) {
  cv::Mat out;
  raw.convertTo(out, CV_32F, fit.gain, fit.offset);
  return cv::max(out, 0.0f);
}

GreyDifference greyDifference(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  GreyDifference d;
  double sum = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      const double e = std::abs(a.at<float>(y, x) - b.at<float>(y, x));
      d.max_levels = std::max(d.max_levels, e);
      sum += e;
      ++d.pixels;
    }
  if (d.pixels > 0) d.mean_levels = sum / static_cast<double>(d.pixels);
  return d;
}

BlendUniformity blendUniformity(const cv::Mat& white, const cv::Mat& black,
                                const std::vector<cv::Mat>& singles, const cv::Mat& mask,
                                double min_light_fraction) {
  std::vector<cv::Mat> lit;
  std::vector<double> thresholds;
  for (const auto& s : singles) {
    lit.push_back(s - black);
    thresholds.push_back(lightThreshold(lit.back(), min_light_fraction));
  }
  BlendUniformity u;
  std::vector<float> overlap;
  double single_sum = 0;
  std::size_t within10 = 0, bounded = 0;
  for (int y = 0; y < white.rows; ++y)
    for (int x = 0; x < white.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      int n = 0;
      double sum = 0, lo = 1e300, hi = 0;
      for (std::size_t j = 0; j < lit.size(); ++j) {
        const double l = lit[j].at<float>(y, x);
        // A projector that lights nothing of the view has a threshold of 0: no light is not lit.
        if (!(l > 0) || l < thresholds[j]) continue;
        ++n;
        sum += l;
        lo = std::min(lo, l);
        hi = std::max(hi, l);
      }
      if (n == 0) continue;
      const double w = white.at<float>(y, x) - black.at<float>(y, x);
      const double s = w / (sum / n);
      if (n == 1) {
        single_sum += s;
        ++u.single_pixels;
        continue;
      }
      overlap.push_back(static_cast<float>(s));
      if (std::abs(s - 1) <= 0.1) ++within10;
      if (w >= 0.98 * lo && w <= 1.02 * hi) ++bounded;
    }
  u.overlap_pixels = overlap.size();
  if (u.single_pixels > 0) u.single_mean = single_sum / static_cast<double>(u.single_pixels);
  if (!overlap.empty()) {
    double sum = 0;
    for (float s : overlap) sum += s;
    u.overlap_mean = sum / static_cast<double>(overlap.size());
    u.overlap_p05 = percentile(overlap, 0.05);
    u.overlap_p95 = percentile(overlap, 0.95);
    u.overlap_within_10pct = static_cast<double>(within10) / static_cast<double>(overlap.size());
    u.overlap_within_bounds = static_cast<double>(bounded) / static_cast<double>(overlap.size());
  }
  return u;
}

cv::Mat sideBySide(const cv::Mat& viewer_levels, const cv::Mat& desired_levels,
                   const cv::Mat& mask) {
  cv::Mat out(viewer_levels.rows, viewer_levels.cols * 2, CV_8UC3);
  for (int y = 0; y < viewer_levels.rows; ++y)
    for (int x = 0; x < viewer_levels.cols; ++x) {
      const auto v = cv::saturate_cast<std::uint8_t>(viewer_levels.at<float>(y, x));
      const auto d = cv::saturate_cast<std::uint8_t>(desired_levels.at<float>(y, x));
      out.at<cv::Vec3b>(y, x) =
          mask.at<std::uint8_t>(y, x) ? cv::Vec3b(v, v, v) : cv::Vec3b(0, 0, 96);
      out.at<cv::Vec3b>(y, x + viewer_levels.cols) = cv::Vec3b(d, d, d);
    }
  return out;
}

cv::Mat overlapMap(const cv::Mat& black, const std::vector<cv::Mat>& singles,
                   double min_light_fraction) {
  cv::Mat count(black.size(), CV_32S, cv::Scalar(0));
  for (const auto& s : singles) {
    const cv::Mat lit = s - black;
    cv::Mat on = lit >= lightThreshold(lit, min_light_fraction);
    cv::Mat one;
    on.convertTo(one, CV_32S, 1.0 / 255);
    count += one;
  }
  const cv::Vec3b colours[4] = {{0, 0, 0}, {128, 128, 128}, {255, 128, 0}, {0, 0, 255}};
  cv::Mat out(black.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      out.at<cv::Vec3b>(y, x) = colours[std::min(count.at<int>(y, x), 3)];
  return out;
}

}  // namespace procam::unit
