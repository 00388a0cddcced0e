#include "hw/sim/camera_sensor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sched/wake_latency.hpp"

namespace procam::hw::sim {
namespace {

// Rows per noise stream: bands are read out in parallel, each from its own stream, so an image
// does not depend on how many threads read it.
constexpr int kBandRows = 16;

// From this mean on, a Poisson draw is taken as normal (its skew, 1/sqrt(mean), is below 0.2).
constexpr double kNormalPoissonMean = 30;

std::uint64_t bandSeed(std::uint64_t seed, int band) {
  // A SplitMix64 finaliser over (seed, band): seeds that differ by the generator's own increment
  // would give overlapping streams.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(band) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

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
  return normal_(rng_);
}

double NoiseStream::poisson(double mean) {
  if (mean <= 0) return 0;
  if (mean < kNormalPoissonMean) {
    // Inversion from one uniform: walk the cumulative distribution up from k = 0.
    const double u = uniform();
    double p = std::exp(-mean), cdf = p;
    int k = 0;
    while (u > cdf && p > 0) {
      ++k;
      p *= mean / k;
      cdf += p;
    }
    return k;
  }
  const double e = std::max(0.0, mean + std::sqrt(mean) * normal());
  return static_cast<double>(static_cast<std::int64_t>(e + 0.5));  // rounds (e >= 0)
}

double expectedLevel(const CameraSensorSpec& sensor, double electrons) {
  return Response(sensor)(electrons);
}

cv::Mat readOutSensor(const CameraSensorSpec& sensor, const cv::Mat& electrons,
                      std::uint64_t seed) {
  // A new matrix for the blur: assigned from `electrons` it would share its data, and the blur
  // would overwrite the caller's signal.
  cv::Mat optical;
  if (sensor.defocus_px > 0)
    cv::GaussianBlur(electrons, optical, cv::Size(0, 0), sensor.defocus_px, sensor.defocus_px,
                     cv::BORDER_REPLICATE);
  else
    optical = electrons;
  const Response response(sensor);
  const bool eight = sensor.bits == 8;
  cv::Mat out(electrons.size(), eight ? CV_8UC1 : CV_16UC1);
  const double read_sd = sensor.read_noise_e, read_var = read_sd * read_sd;
  const int bands = (optical.rows + kBandRows - 1) / kBandRows;
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) {
      NoiseStream noise(bandSeed(seed, band));
      const int y_end = std::min(optical.rows, (band + 1) * kBandRows);
      for (int y = band * kBandRows; y < y_end; ++y) {
        const float* src = optical.ptr<float>(y);
        std::uint8_t* d8 = eight ? out.ptr<std::uint8_t>(y) : nullptr;
        std::uint16_t* d16 = eight ? nullptr : out.ptr<std::uint16_t>(y);
        for (int x = 0; x < optical.cols; ++x) {
          double e = std::max(0.0f, src[x]);
          if (sensor.shot_noise && e >= kNormalPoissonMean) {
            // Shot and read noise together: a normal of variance mean + read^2, one draw.
            e += std::sqrt(e + read_var) * noise.normal();
          } else {
            if (sensor.shot_noise) e = noise.poisson(e);
            if (read_sd > 0) e += read_sd * noise.normal();
          }
          // response() is clamped to [0, full scale]: adding a half and truncating rounds.
          const auto level = static_cast<unsigned>(response(e) + 0.5);
          if (eight)
            d8[x] = static_cast<std::uint8_t>(level);
          else
            d16[x] = static_cast<std::uint16_t>(level);
        }
      }
    }
  });
  return out;
}

}  // namespace procam::hw::sim
