#pragma once
// Standard normal draws by the ziggurat method (Marsaglia and Tsang, "The Ziggurat Method for
// Generating Random Variables", J. Statistical Software 5(8), 2000), 128 layers. The sensor draws
// one or two normals per pixel and every capture of the job goes through it: Box-Muller's log,
// sqrt and sincos per pair were the largest single cost of a simulated capture. Here ~99 % of
// draws take one 64-bit random number, a table look-up and a compare.
#include <array>
#include <cstdint>

#include "sched/wake_latency.hpp"

namespace procam::hw::sim {

class ZigguratNormal {
 public:
  // A standard normal variate from the stream's next numbers. The common case is inline.
  double operator()(sched::SplitMix64& rng) const {
    const std::uint64_t bits = rng.next();
    const int layer = static_cast<int>(bits & (kLayers - 1));
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // the 53 high bits
    if (u < inner_[layer]) {
      const double x = u * edge_[layer];
      return (bits >> 7) & 1u ? -x : x;
    }
    return edgeCase(rng, bits);
  }

  // The process-wide table (built once; immutable, so shared by threads).
  static const ZigguratNormal& instance();

 private:
  ZigguratNormal();
  // A draw that fell outside its layer's inner rectangle: the wedge test, the tail, or a retry.
  double edgeCase(sched::SplitMix64& rng, std::uint64_t bits) const;
  double tail(sched::SplitMix64& rng, bool negative) const;

  static constexpr int kLayers = 128;
  // edge_[i]: the right edge of layer i (edge_[0] is the base layer's width including the
  // tail, edge_[kLayers] = 0); inner_[i] = edge_[i + 1] / edge_[i], the part of layer i that
  // lies wholly under the curve; height_[i] = exp(-edge_[i]^2 / 2).
  std::array<double, kLayers + 1> edge_{}, height_{};
  std::array<double, kLayers> inner_{};
};

}  // namespace procam::hw::sim
