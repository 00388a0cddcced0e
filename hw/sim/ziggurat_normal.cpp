#include "hw/sim/ziggurat_normal.hpp"

#include <cmath>

namespace procam::hw::sim {
namespace {

// Marsaglia and Tsang's constants for 128 layers: where the tail starts, and the area of each
// layer under exp(-x^2 / 2) (the base layer: its rectangle plus the tail).
constexpr double kTailStart = 3.442619855899;
constexpr double kLayerArea = 9.91256303526217e-3;

double density(double x) {
  return std::exp(-0.5 * x * x);
}

}  // namespace

ZigguratNormal::ZigguratNormal() {
  edge_[0] = kLayerArea / density(kTailStart);
  edge_[1] = kTailStart;
  for (int i = 1; i < kLayers; ++i) {
    // Layer i spans heights density(edge_[i]) to density(edge_[i + 1]) and has area kLayerArea.
    const double top = density(edge_[i]) + kLayerArea / edge_[i];
    edge_[i + 1] = top >= 1.0 ? 0.0 : std::sqrt(-2.0 * std::log(top));
  }
  edge_[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) height_[i] = density(edge_[i]);
  for (int i = 0; i < kLayers; ++i) inner_[i] = edge_[i + 1] / edge_[i];
  inner_[0] = kTailStart / edge_[0];  // the base layer's rectangle ends where the tail starts
}

const ZigguratNormal& ZigguratNormal::instance() {
  static const ZigguratNormal table;
  return table;
}

double ZigguratNormal::tail(sched::SplitMix64& rng, bool negative) const {
  // Marsaglia (1964): x = -ln(u1) / r, accepted when -2 ln(u2) > x^2; r + x is then distributed
  // as the normal beyond r.
  for (;;) {
    const double x = -std::log1p(-rng.uniform()) / kTailStart;
    const double y = -std::log1p(-rng.uniform());
    if (2.0 * y > x * x) return negative ? -(kTailStart + x) : kTailStart + x;
  }
}

double ZigguratNormal::edgeCase(sched::SplitMix64& rng, std::uint64_t bits) const {
  for (;;) {
    const int layer = static_cast<int>(bits & (kLayers - 1));
    const bool negative = (bits >> 7) & 1u;
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
    const double x = u * edge_[layer];
    if (u < inner_[layer]) return negative ? -x : x;
    if (layer == 0) return tail(rng, negative);
    // The wedge between the layer's inner rectangle and the curve: accept under the curve.
    const double y = height_[layer] + rng.uniform() * (height_[layer + 1] - height_[layer]);
    if (y < density(x)) return negative ? -x : x;
    bits = rng.next();
  }
}

}  // namespace procam::hw::sim
