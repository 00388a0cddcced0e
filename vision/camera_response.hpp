#pragma once
// The camera's response curve, measured with the projector: a ramp of projected intensities is
// imaged, and since a DLP's light is linear in its mirrors' on-time, a ramp made of bit-plane duty
// cycles is linear by construction. At every sampled pixel the captured value follows
//   Z_ij = f(a_i L_j + b_i)      (a_i: albedo and geometry, b_i: ambient light, L_j: ramp level),
// so the inverse response g = f^-1, a piecewise-linear curve over the pixel values, satisfies
// g(Z_ij) = a_i L_j + b_i. For a given g the best a_i, b_i are a line fit, so eliminating them
// leaves a linear least-squares problem in g alone (plus a second-difference smoothness term, as
// in Debevec & Malik 1997, whose exposure times are here the ramp levels). The gauge is
// g(0) = 0 and g(full scale) = 1, which is also the truth for a camera without black offset.
#include <cstddef>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

struct CameraResponse {
  int bits = 8;               // 8..16
  std::vector<double> knots;  // g at pixel values i * fullScale() / (knots.size() - 1)
  double rms_residual = 0;    // of the fit, in linear units (0..1)
  std::size_t pixels_used = 0;

  double fullScale() const { return double((1 << bits) - 1); }
  // Pixel value -> linear irradiance (0..1 over the camera's range).
  double linearize(double value) const;
  // Any single-channel image -> CV_32F linear irradiance.
  cv::Mat linearize(const cv::Mat& image) const;
  // The identity (a linear camera), for cameras known to be linear.
  static CameraResponse linear(int bits);
};

struct ResponseOptions {
  int knots = 33;
  double smoothness = 1e-3;  // weight of squared second differences, per sample
  std::size_t max_pixels = 3000;
  double low = 0.01, high = 0.97;  // samples outside (fractions of full scale) are clipped: unused
};

// captures: one image per ramp level (CV_8U or CV_16U, one size); levels: the ramp's linear
// projector output, 0..1, at least 4 distinct. bits: the capture's significant bits (8..16).
std::expected<CameraResponse, std::string> fitCameraResponse(std::span<const cv::Mat> captures,
                                                             std::span<const double> levels,
                                                             int bits,
                                                             const ResponseOptions& options = {});

}  // namespace procam::vision
