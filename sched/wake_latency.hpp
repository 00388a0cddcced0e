#pragma once
// Models of the scheduling latency between a timed wait's deadline and the thread running again.
// The simulated clock adds one draw to every timed wake of a seat that carries a model, so the
// executive can be tested against fixed, seeded-random or measured (cyclictest histogram) delays.
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "sched/time.hpp"

namespace procam::sched {

class WakeLatency {
 public:
  virtual ~WakeLatency() = default;
  virtual Nanos next() = 0;
};

class FixedWakeLatency final : public WakeLatency {
 public:
  explicit FixedWakeLatency(Nanos latency) : latency_(latency) {}
  Nanos next() override { return latency_; }

 private:
  Nanos latency_;
};

// A small, fully specified generator (SplitMix64): the same seed gives the same draws on every
// platform and standard library, which std::*_distribution does not promise (I9).
// Inline: the simulated sensor draws several numbers per pixel, and a call per draw cost more
// than the draw.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    // Steele, Lea, Flood: "Fast splittable pseudorandom number generators" (OOPSLA 2014).
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

// Latency = base + an exponential tail of the given mean, truncated at `max`: a common shape of
// wake-up latency on a loaded general-purpose kernel.
class RandomWakeLatency final : public WakeLatency {
 public:
  RandomWakeLatency(std::uint64_t seed, Nanos base, Nanos tail_mean, Nanos max);
  Nanos next() override;

 private:
  SplitMix64 rng_;
  Nanos base_, tail_mean_, max_;
};

// Draws latencies with the distribution of a cyclictest histogram (`cyclictest -h N` output:
// one line per microsecond bucket, "<usec> <count> [<count> per further thread]", comments '#').
// The text comes from the caller, which reads files through procam's bounded reader.
class HistogramWakeLatency final : public WakeLatency {
 public:
  static std::expected<HistogramWakeLatency, std::string> fromText(const std::string& text,
                                                                   const std::string& name,
                                                                   std::uint64_t seed);
  Nanos next() override;
  std::uint64_t totalCount() const { return cumulative_.empty() ? 0 : cumulative_.back(); }

 private:
  HistogramWakeLatency(std::vector<std::int64_t> bucket_us, std::vector<std::uint64_t> cumulative,
                       std::uint64_t seed);
  std::vector<std::int64_t> bucket_us_;
  std::vector<std::uint64_t> cumulative_;
  SplitMix64 rng_;
};

}  // namespace procam::sched
