#include "hw/sim/camera_sensor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sched/wake_latency.hpp"

namespace procam::hw::sim {
namespace {

double fullScale(int bits) {
  return static_cast<double>((1u << bits) - 1u);
}

// signal (electrons) -> output level, before rounding.
struct Response {
  double to_unit, inv_gamma, scale;
  bool linear;
  explicit Response(const CameraSensorSpec& s)
      : to_unit(s.gain / s.full_well_e),
        inv_gamma(1.0 / s.gamma),
        scale(fullScale(s.bits)),
        linear(s.gamma == 1.0) {}
  double operator()(double e) const {
    const double u = std::clamp(e * to_unit, 0.0, 1.0);
    return (linear ? u : std::pow(u, inv_gamma)) * scale;
  }
};

}  // namespace

NoiseStream::NoiseStream(std::uint64_t seed) : rng_(seed) {}

double NoiseStream::uniform() {
  return rng_.uniform();
}

double NoiseStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * 3.14159265358979323846 * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

double NoiseStream::poisson(double mean) {
  if (mean <= 0) return 0;
  if (mean < 30) {
    const double limit = std::exp(-mean);
    double prod = uniform();
    int k = 0;
    while (prod > limit) {
      ++k;
      prod *= uniform();
    }
    return k;
  }
  return std::max(0.0, std::round(mean + std::sqrt(mean) * normal()));
}

double expectedLevel(const CameraSensorSpec& sensor, double electrons) {
  return Response(sensor)(electrons);
}

cv::Mat readOutSensor(const CameraSensorSpec& sensor, const cv::Mat& electrons,
                      std::uint64_t seed) {
  cv::Mat optical = electrons;
  if (sensor.defocus_px > 0) {
    cv::GaussianBlur(electrons, optical, cv::Size(0, 0), sensor.defocus_px, sensor.defocus_px,
                     cv::BORDER_REPLICATE);
  }
  const Response response(sensor);
  NoiseStream noise(seed);
  const bool eight = sensor.bits == 8;
  cv::Mat out(electrons.size(), eight ? CV_8UC1 : CV_16UC1);
  const double read_sd = sensor.read_noise_e;
  for (int y = 0; y < optical.rows; ++y) {
    const float* src = optical.ptr<float>(y);
    std::uint8_t* d8 = eight ? out.ptr<std::uint8_t>(y) : nullptr;
    std::uint16_t* d16 = eight ? nullptr : out.ptr<std::uint16_t>(y);
    for (int x = 0; x < optical.cols; ++x) {
      double e = std::max(0.0f, src[x]);
      if (sensor.shot_noise) e = noise.poisson(e);
      if (read_sd > 0) e += read_sd * noise.normal();
      const double level = std::round(response(e));
      if (eight)
        d8[x] = static_cast<std::uint8_t>(level);
      else
        d16[x] = static_cast<std::uint16_t>(level);
    }
  }
  return out;
}

}  // namespace procam::hw::sim
