#include "vision/change_detection.hpp"
#include "vision/opencv_error.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace procam::vision {

const char* changeKindName(ChangeKind k) {
  switch (k) {
    case ChangeKind::kNone:
      return "none";
    case ChangeKind::kNoise:
      return "noise";
    case ChangeKind::kSurfaceChanged:
      return "surface changed";
    case ChangeKind::kDrift:
      return "drift";
    case ChangeKind::kDriftAndChange:
      return "drift and surface changed";
  }
  return "?";
}

namespace {

cv::Point2d applyH(const cv::Matx33d& H, double u, double v) {
  const cv::Vec3d q = H * cv::Vec3d(u, v, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

// Connected groups of differing pixels: large ones are change, the rest noise.
void classify(const cv::Mat& differs, const ChangeOptions& o, bool drift, ChangeReport& r) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(differs, labels, stats, centroids, 8, CV_32S);
  r.changed = cv::Mat(differs.size(), CV_8U, cv::Scalar(0));
  std::vector<char> big(std::size_t(n), 0);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area >= o.min_region_px) {
      big[std::size_t(i)] = 1;
      r.regions.push_back(
          {cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                    stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)),
           area});
    } else {
      r.noisy_pixels += std::size_t(area);
    }
  }
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (big[std::size_t(labels.at<int>(y, x))]) {
        r.changed.at<uchar>(y, x) = 255;
        r.pixels.push_back(y * labels.cols + x);
      }
  const bool change = !r.regions.empty();
  r.kind = drift ? (change ? ChangeKind::kDriftAndChange : ChangeKind::kDrift)
                 : (change ? ChangeKind::kSurfaceChanged
                           : (r.noisy_pixels ? ChangeKind::kNoise : ChangeKind::kNone));
}

std::expected<void, std::string> checkPair(const cv::Mat& a, const cv::Mat& b, int type,
                                           const char* what) {
  if (a.empty() || b.empty() || a.type() != type || b.type() != type || a.size() != b.size())
    return std::unexpected(std::string("change detection: ") + what +
                           " maps must be non-empty, of one size and type");
  return {};
}

}  // namespace

std::expected<ChangeReport, std::string> detectCodeChange(const cv::Mat& rc, const cv::Mat& rr,
                                                          const cv::Mat& nc, const cv::Mat& nr,
                                                          const ChangeOptions& o) {
  if (auto ok = checkPair(rc, nc, CV_32F, "column"); !ok) return std::unexpected(ok.error());
  if (auto ok = checkPair(rr, nr, CV_32F, "row"); !ok) return std::unexpected(ok.error());
  if (rc.size() != rr.size())
    return std::unexpected("change detection: column and row maps differ in size");
  if (!(o.noise > 0)) return std::unexpected("change detection: noise must be positive");
  try {
    ChangeReport r;
    const double gate = o.k_sigma * std::sqrt(2.0) * o.noise;
    std::vector<cv::Point2f> before, after;
    for (int y = 0; y < rc.rows; y += 2)
      for (int x = 0; x < rc.cols; x += 2) {
        const float a = rc.at<float>(y, x), b = rr.at<float>(y, x), c = nc.at<float>(y, x),
                    d = nr.at<float>(y, x);
        if (std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d)) {
          before.emplace_back(a, b);
          after.emplace_back(c, d);
        }
      }
    if (before.empty())
      return std::unexpected(
          "change detection: no pixel is valid in both code sets (empty or "
          "NaN-only maps)");
    bool drift = false;
    if (before.size() >= 8) {
      std::vector<uchar> inlier;
      const cv::Mat H = cv::findHomography(before, after, cv::RANSAC, gate, inlier, 2000, 0.999);
      if (!H.empty()) {
        const cv::Matx33d Hm(H.ptr<double>());
        double s2 = 0;
        for (const auto& p : before) {
          const cv::Point2d q = applyH(Hm, p.x, p.y);
          s2 += std::pow(q.x - p.x, 2) + std::pow(q.y - p.y, 2);
        }
        const double mag = std::sqrt(s2 / double(before.size()));
        const double fraction = double(cv::countNonZero(inlier)) / double(before.size());
        if (fraction >= o.drift_min_fraction && mag >= o.drift_min) {
          drift = true;
          r.drift = Hm;
          r.drift_magnitude = mag;
        }
      }
    }
    // Under drift the edges of the lit area (the projector's border, shadow edges) move with it:
    // validity flips within a band of the reference's edges belong to the drift.
    cv::Mat edge_band(rc.size(), CV_8U, cv::Scalar(0));
    if (drift) {
      cv::Mat valid = (rc == rc) & (rr == rr), grown, shrunk;
      const int band = int(std::ceil(r.drift_magnitude)) + 1;
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * band + 1, 2 * band + 1});
      cv::dilate(valid, grown, k);
      cv::erode(valid, shrunk, k);
      edge_band = grown & ~shrunk;
    }
    cv::Mat differs(rc.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < rc.rows; ++y)
      for (int x = 0; x < rc.cols; ++x) {
        const float a = rc.at<float>(y, x), b = rr.at<float>(y, x), c = nc.at<float>(y, x),
                    d = nr.at<float>(y, x);
        const bool va = std::isfinite(a) && std::isfinite(b),
                   vb = std::isfinite(c) && std::isfinite(d);
        if (va != vb) {
          if (!edge_band.at<uchar>(y, x)) differs.at<uchar>(y, x) = 255;
          continue;
        }
        if (!va) continue;
        ++r.compared;
        const cv::Point2d p = drift ? applyH(r.drift, a, b) : cv::Point2d(a, b);
        if (std::hypot(c - p.x, d - p.y) > gate) differs.at<uchar>(y, x) = 255;
      }
    classify(differs, o, drift, r);
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("change detection: " + openCvRefusal(e));
  }
}

std::expected<ChangeReport, std::string> detectDepthChange(const cv::Mat& a, const cv::Mat& b,
                                                           const ChangeOptions& o) {
  if (auto ok = checkPair(a, b, CV_32FC3, "point"); !ok) return std::unexpected(ok.error());
  if (!(o.noise > 0)) return std::unexpected("change detection: noise must be positive");
  try {
    ChangeReport r;
    cv::Mat differs(a.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        const cv::Vec3f p = a.at<cv::Vec3f>(y, x), q = b.at<cv::Vec3f>(y, x);
        const bool va = std::isfinite(p[2]), vb = std::isfinite(q[2]);
        if (va != vb) differs.at<uchar>(y, x) = 255;
        if (!va || !vb) continue;
        ++r.compared;
        if (std::abs(cv::norm(p) - cv::norm(q)) > o.k_sigma * std::sqrt(2.0) * o.noise)
          differs.at<uchar>(y, x) = 255;
      }
    if (r.compared == 0)
      return std::unexpected("change detection: no pixel is valid in both point maps");
    classify(differs, o, false, r);
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("change detection: " + openCvRefusal(e));
  }
}

std::expected<ChangeReport, std::string> detectTextureChange(const cv::Mat& ref, const cv::Mat& cur,
                                                             const ChangeOptions& o) {
  if (ref.empty() || cur.empty() || ref.size() != cur.size() || ref.channels() != 1 ||
      cur.channels() != 1)
    return std::unexpected(
        "change detection: texture images must be single-channel, non-empty, "
        "of one size");
  try {
    ChangeReport r;
    cv::Mat a, b;
    ref.convertTo(a, CV_64F);
    cur.convertTo(b, CV_64F);
    double response = 0;
    const cv::Point2d shift = cv::phaseCorrelate(a, b, cv::noArray(), &response);
    const double mag = std::hypot(shift.x, shift.y);
    const bool drift = mag >= o.drift_min && response > 0.1;
    if (drift) {
      r.drift = cv::Matx33d(1, 0, shift.x, 0, 1, shift.y, 0, 0, 1);
      r.drift_magnitude = mag;
      const cv::Matx23d M(1, 0, shift.x, 0, 1, shift.y);
      cv::warpAffine(a, a, M, a.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                     cv::Scalar(std::numeric_limits<double>::quiet_NaN()));
    }
    // Local ZNCC from box-filtered moments.
    const cv::Size win(o.zncc_window_px, o.zncc_window_px);
    cv::Mat valid = (a == a);  // not NaN after the warp
    cv::Mat a0 = a.clone();
    a0.setTo(0, ~valid);
    cv::Mat ma, mb, maa, mbb, mab;
    cv::boxFilter(a0, ma, CV_64F, win);
    cv::boxFilter(b, mb, CV_64F, win);
    cv::boxFilter(a0.mul(a0), maa, CV_64F, win);
    cv::boxFilter(b.mul(b), mbb, CV_64F, win);
    cv::boxFilter(a0.mul(b), mab, CV_64F, win);
    cv::Mat validw;
    cv::erode(valid, validw, cv::Mat(), cv::Point(-1, -1), o.zncc_window_px / 2 + 1);
    cv::Mat differs(a.size(), CV_8U, cv::Scalar(0));
    // Texture needs contrast: below this standard deviation a window holds no texture (shadow).
    const double min_sd = 4.0 * std::max(1e-6, o.noise);
    for (int y = 0; y < a.rows; ++y)
      for (int x = 0; x < a.cols; ++x) {
        if (!validw.at<uchar>(y, x)) continue;
        const double va = maa.at<double>(y, x) - std::pow(ma.at<double>(y, x), 2);
        const double vb = mbb.at<double>(y, x) - std::pow(mb.at<double>(y, x), 2);
        const bool ta = va > min_sd * min_sd, tb = vb > min_sd * min_sd;
        if (!ta && !tb) continue;
        ++r.compared;
        if (ta != tb) {
          differs.at<uchar>(y, x) = 255;
          continue;
        }
        const double zncc =
            (mab.at<double>(y, x) - ma.at<double>(y, x) * mb.at<double>(y, x)) / std::sqrt(va * vb);
        if (zncc < o.min_zncc) differs.at<uchar>(y, x) = 255;
      }
    if (r.compared == 0)
      return std::unexpected("change detection: neither image shows any texture");
    classify(differs, o, drift, r);
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("change detection: " + openCvRefusal(e));
  }
}

cv::Mat makeRandomTexture(cv::Size size, int dot_px, std::uint64_t seed) {
  dot_px = std::max(1, dot_px);
  std::mt19937_64 rng(seed);
  cv::Mat small((size.height + dot_px - 1) / dot_px, (size.width + dot_px - 1) / dot_px, CV_8U);
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) small.at<uchar>(y, x) = (rng() & 1) ? 255 : 0;
  cv::Mat big;
  cv::resize(small, big, cv::Size(small.cols * dot_px, small.rows * dot_px), 0, 0,
             cv::INTER_NEAREST);
  return big(cv::Rect(0, 0, size.width, size.height)).clone();
}

}  // namespace procam::vision
