#include "vision/camera_response.hpp"

#include <algorithm>
#include <cmath>

namespace procam::vision {

double CameraResponse::linearize(double value) const {
  if (knots.size() < 2) return value / fullScale();
  const double t = std::clamp(value / fullScale(), 0.0, 1.0) * double(knots.size() - 1);
  const std::size_t i = std::min(knots.size() - 2, std::size_t(t));
  const double f = t - double(i);
  return knots[i] * (1 - f) + knots[i + 1] * f;
}

cv::Mat CameraResponse::linearize(const cv::Mat& image) const {
  cv::Mat in;
  image.convertTo(in, CV_64F);
  cv::Mat out(image.size(), CV_32F);
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) out.at<float>(y, x) = float(linearize(in.at<double>(y, x)));
  return out;
}

CameraResponse CameraResponse::linear(int bits) {
  CameraResponse r;
  r.bits = bits;
  r.knots = {0.0, 1.0};
  return r;
}

std::expected<CameraResponse, std::string> fitCameraResponse(std::span<const cv::Mat> caps,
                                                             std::span<const double> levels,
                                                             int bits, const ResponseOptions& o) {
  if (bits < 8 || bits > 16)
    return std::unexpected("camera response: bits " + std::to_string(bits) + ", expected 8..16");
  if (caps.size() != levels.size() || caps.size() < 4)
    return std::unexpected("camera response: " + std::to_string(caps.size()) + " captures and " +
                           std::to_string(levels.size()) +
                           " ramp levels, expected the same number, at least 4");
  for (std::size_t j = 0; j < caps.size(); ++j) {
    if (caps[j].empty() || caps[j].channels() != 1 ||
        (caps[j].depth() != CV_8U && caps[j].depth() != CV_16U) || caps[j].size() != caps[0].size())
      return std::unexpected("camera response: capture " + std::to_string(j) +
                             " is not a single-channel 8/16-bit image of the first one's size");
    if (!(levels[j] >= 0 && levels[j] <= 1))
      return std::unexpected("camera response: ramp level " + std::to_string(j) + " is " +
                             std::to_string(levels[j]) + ", expected 0..1");
  }
  if (o.knots < 4) return std::unexpected("camera response: at least 4 knots");
  CameraResponse r;
  r.bits = bits;
  const double full = r.fullScale();
  const int K = o.knots;
  const int F = K - 2;  // free knots (first and last fixed by the gauge)
  std::vector<cv::Mat> img(caps.size());
  for (std::size_t j = 0; j < caps.size(); ++j) caps[j].convertTo(img[j], CV_64F);

  // Pixels with a usable dynamic range across the ramp, on an even grid.
  const cv::Size size = caps[0].size();
  const double step = std::max(1.0, std::sqrt(double(size.area()) / double(o.max_pixels)));
  cv::Mat M = cv::Mat::zeros(F, F, CV_64F), b = cv::Mat::zeros(F, 1, CV_64F);
  std::vector<double> rowbasis;  // J x K design of one pixel
  std::size_t samples = 0;
  for (double yy = step / 2; yy < size.height; yy += step)
    for (double xx = step / 2; xx < size.width; xx += step) {
      const int x = int(xx), y = int(yy);
      std::vector<double> Z, L;
      for (std::size_t j = 0; j < img.size(); ++j) {
        const double z = img[j].at<double>(y, x);
        if (z < o.low * full || z > o.high * full) continue;
        Z.push_back(z);
        L.push_back(levels[j]);
      }
      const std::size_t J = Z.size();
      if (J < 4) continue;
      const double lmin = *std::min_element(L.begin(), L.end()),
                   lmax = *std::max_element(L.begin(), L.end());
      if (lmax - lmin < 0.1) continue;
      // P = I - A (A^T A)^-1 A^T with A = [L 1]: removes the pixel's own gain and offset.
      cv::Mat A(int(J), 2, CV_64F);
      for (std::size_t j = 0; j < J; ++j)
        A.at<double>(int(j), 0) = L[j], A.at<double>(int(j), 1) = 1;
      const cv::Mat P = cv::Mat::eye(int(J), int(J), CV_64F) - A * (A.t() * A).inv() * A.t();
      cv::Mat B = cv::Mat::zeros(int(J), K, CV_64F);
      for (std::size_t j = 0; j < J; ++j) {
        const double t = Z[j] / full * (K - 1);
        const int i = std::min(K - 2, int(t));
        B.at<double>(int(j), i) = 1 - (t - i);
        B.at<double>(int(j), i + 1) = t - i;
      }
      const cv::Mat PB = P * B;                  // J x K
      const cv::Mat Bf = PB.colRange(1, K - 1);  // free knots
      const cv::Mat Bl = PB.col(K - 1);          // the knot fixed at 1 (knot 0 is 0)
      M += Bf.t() * Bf;
      b -= Bf.t() * Bl;
      ++r.pixels_used;
      samples += J;
    }
  if (r.pixels_used < 10)
    return std::unexpected(
        "camera response: only " + std::to_string(r.pixels_used) +
        " pixels have at least 4 unclipped samples over the ramp, expected at "
        "least 10 (is the projector lighting the scene? is the ramp too short?)");
  // Smoothness: second differences over all K knots (fixed ones move to the right-hand side).
  const double lambda = o.smoothness * double(samples);
  for (int i = 1; i + 1 < K; ++i) {
    double coef[3] = {1, -2, 1};
    int idx[3] = {i - 1, i, i + 1};
    double rhs = 0;
    for (int a = 0; a < 3; ++a)
      if (idx[a] == K - 1) rhs -= coef[a];
    for (int a = 0; a < 3; ++a) {
      const int fa = idx[a] - 1;
      if (fa < 0 || fa >= F) continue;
      b.at<double>(fa) += lambda * coef[a] * rhs;
      for (int c = 0; c < 3; ++c) {
        const int fc = idx[c] - 1;
        if (fc < 0 || fc >= F) continue;
        M.at<double>(fa, fc) += lambda * coef[a] * coef[c];
      }
    }
  }
  cv::Mat g;
  if (!cv::solve(M, b, g, cv::DECOMP_CHOLESKY) && !cv::solve(M, b, g, cv::DECOMP_SVD))
    return std::unexpected("camera response: the fit is singular");
  r.knots.assign(std::size_t(K), 0.0);
  r.knots[std::size_t(K - 1)] = 1.0;
  for (int i = 0; i < F; ++i) r.knots[std::size_t(i + 1)] = g.at<double>(i);
  // A response must rise: a clear dip means the ramp or the scene was not steady.
  for (int i = 1; i < K; ++i)
    if (r.knots[std::size_t(i)] < r.knots[std::size_t(i - 1)] - 0.02)
      return std::unexpected("camera response: the fitted curve falls between pixel values " +
                             std::to_string(int((i - 1) * full / (K - 1))) + " and " +
                             std::to_string(int(i * full / (K - 1))) +
                             ", expected a rising curve (did the scene or the light change "
                             "during the ramp?)");
  for (int i = 1; i < K; ++i)
    r.knots[std::size_t(i)] = std::max(r.knots[std::size_t(i)], r.knots[std::size_t(i - 1)]);
  // Fit residual: per pixel, a line fit of g(Z) against the ramp levels.
  double s2 = 0;
  std::size_t n = 0;
  for (double yy = step / 2; yy < size.height; yy += step)
    for (double xx = step / 2; xx < size.width; xx += step) {
      std::vector<double> G, L;
      for (std::size_t j = 0; j < img.size(); ++j) {
        const double z = img[j].at<double>(int(yy), int(xx));
        if (z < o.low * full || z > o.high * full) continue;
        G.push_back(r.linearize(z));
        L.push_back(levels[j]);
      }
      if (G.size() < 4) continue;
      double sl = 0, sg = 0, sll = 0, slg = 0;
      const double m = double(G.size());
      for (std::size_t j = 0; j < G.size(); ++j)
        sl += L[j], sg += G[j], sll += L[j] * L[j], slg += L[j] * G[j];
      const double den = m * sll - sl * sl;
      if (std::abs(den) < 1e-12) continue;
      const double a = (m * slg - sl * sg) / den, c = (sg - a * sl) / m;
      for (std::size_t j = 0; j < G.size(); ++j) s2 += std::pow(G[j] - (a * L[j] + c), 2), ++n;
    }
  r.rms_residual = n ? std::sqrt(s2 / double(n)) : 0.0;
  return r;
}

}  // namespace procam::vision
