// The sensor's noise against the distributions it claims: ziggurat normals against the normal
// CDF (Kolmogorov-Smirnov over 10^6 draws, and the far tail beyond the ziggurat's base layer),
// small-mean Poisson draws against their probabilities, and a read-out that does not depend on
// how many threads ran it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/camera_sensor.hpp"
#include "hw/sim/ziggurat_normal.hpp"
#include "tests/hw/office_fixtures.hpp"

namespace procam::hw::sim {
namespace {

double normalCdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

TEST(SensorNoise, ZigguratDrawsFollowTheNormalDistribution) {
  sched::SplitMix64 rng(20261213);
  const ZigguratNormal& normal = ZigguratNormal::instance();
  constexpr int kDraws = 1'000'000;
  std::vector<double> x(kDraws);
  for (double& v : x) v = normal(rng);
  std::sort(x.begin(), x.end());
  double ks = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double f = normalCdf(x[static_cast<std::size_t>(i)]);
    ks = std::max({ks, f - static_cast<double>(i) / kDraws, (i + 1.0) / kDraws - f});
  }
  // The 1 % critical value of the KS statistic is 1.63 / sqrt(n) = 0.00163; a wrong layer table
  // or wedge test shifts the CDF by more than that.
  EXPECT_LT(ks, 0.00163);
  // Beyond 3.4426 (where the tail sampler takes over) and beyond 4: both sides, expected counts
  // 2 x 288 and 2 x 31.7 out of 10^6.
  auto beyond = [&](double t) {
    return static_cast<double>(
        std::count_if(x.begin(), x.end(), [t](double v) { return std::fabs(v) > t; }));
  };
  const double tail_34 = 2 * kDraws * normalCdf(-3.442619855899);
  EXPECT_NEAR(beyond(3.442619855899), tail_34, 4 * std::sqrt(tail_34));
  const double tail_4 = 2 * kDraws * normalCdf(-4.0);
  EXPECT_NEAR(beyond(4.0), tail_4, 4 * std::sqrt(tail_4));
  EXPECT_NEAR(
      static_cast<double>(std::count_if(x.begin(), x.end(), [](double v) { return v < 0; })),
      kDraws / 2.0, 4 * std::sqrt(kDraws / 4.0));
}

TEST(SensorNoise, SmallMeanPoissonDrawsFollowTheirProbabilities) {
  NoiseStream noise(7);
  constexpr double kMean = 4.5;
  constexpr int kDraws = 200'000;
  std::vector<int> count(40, 0);
  for (int i = 0; i < kDraws; ++i) {
    const int k = static_cast<int>(noise.poisson(kMean));
    ASSERT_GE(k, 0);
    ++count[static_cast<std::size_t>(std::min(k, 39))];
  }
  double p = std::exp(-kMean);
  for (int k = 0; k < 12; ++k) {
    const double expected = kDraws * p;
    EXPECT_NEAR(count[static_cast<std::size_t>(k)], expected, 5 * std::sqrt(expected) + 1)
        << "k = " << k;
    p *= kMean / (k + 1);
  }
}

TEST(SensorNoise, ReadOutIsTheSameWhateverTheThreadCount) {
  CameraSensorSpec s = test::idealSensor(8);
  s.shot_noise = true;
  s.read_noise_e = 8;
  s.full_well_e = 10000;
  s.defocus_px = 0.5;
  cv::Mat electrons(480, 640, CV_32F);
  cv::randu(electrons, 0, 9000);
  electrons(cv::Rect(0, 0, 64, 48)).setTo(10);  // below the normal approximation's mean
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat one = readOutSensor(s, electrons, 42);
  cv::setNumThreads(std::max(2, threads));
  const cv::Mat many = readOutSensor(s, electrons, 42);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(one, many, cv::NORM_INF), 0.0);
  // And the noise is there: another seed differs, by about the expected spread.
  const cv::Mat other = readOutSensor(s, electrons, 43);
  cv::Mat diff;
  cv::absdiff(one, other, diff);
  EXPECT_GT(cv::mean(diff)[0], 0.5);
}

}  // namespace
}  // namespace procam::hw::sim
