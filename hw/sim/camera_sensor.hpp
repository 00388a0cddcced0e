#pragma once
// A camera's sensor and read-out, from the light focused on it to the numbers it delivers:
// defocus (a Gaussian blur of the optical image), photon shot noise (Poisson), read noise
// (Gaussian), gain, a response curve (gamma) and quantisation to 8 or up to 16 bits. Noise comes
// from SplitMix64 streams seeded per capture and band of rows, so the same seed gives the same
// image (I9) however many threads read it out.
#include <cstdint>

#include <opencv2/core.hpp>

#include "hw/sim/installation.hpp"
#include "hw/sim/ziggurat_normal.hpp"
#include "sched/wake_latency.hpp"

namespace procam::hw::sim {

// `electrons`: CV_32F, the mean photo-electrons per pixel over the exposure. Returns CV_8U for
// 8 bits, CV_16U for more.
cv::Mat readOutSensor(const CameraSensorSpec& sensor, const cv::Mat& electrons, std::uint64_t seed);

// The noise-free level a mean signal gives (the same curve readOutSensor applies), in levels of
// the output's full scale (255, or 2^bits - 1), unrounded. For tests and calibration checks.
double expectedLevel(const CameraSensorSpec& sensor, double electrons);

// Noise of one read-out band: normals by the ziggurat method (ziggurat_normal.hpp), Poisson
// draws by inversion of one uniform below a mean of 30 and a rounded normal above. Exposed for
// the noise tests.
class NoiseStream {
 public:
  explicit NoiseStream(std::uint64_t seed);
  double normal();
  double poisson(double mean);

 private:
  sched::SplitMix64 rng_;
  const ZigguratNormal& normal_ = ZigguratNormal::instance();
  double uniform();
};

}  // namespace procam::hw::sim
