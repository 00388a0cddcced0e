#pragma once
// Wake-up latency statistics in the form cyclictest reports them (microseconds: min, average,
// max, and percentiles from 1 us buckets), so the executive's figures compare directly.
#include <array>
#include <cstdint>
#include <string>

#include "sched/time.hpp"

namespace procam::sched {

class LatencyHistogram {
 public:
  static constexpr int kBuckets = 20'000;  // 1 us each; later samples go to the overflow bucket

  void add(Nanos latency);
  void merge(const LatencyHistogram& other);

  std::uint64_t count() const { return count_; }
  double minUs() const { return count_ ? toMicros(min_) : 0; }
  double maxUs() const { return count_ ? toMicros(max_) : 0; }
  double averageUs() const;
  // The smallest bucket bound at or below which the fraction q of samples lie (q in 0..1).
  double percentileUs(double q) const;
  std::uint64_t overflow() const { return overflow_; }
  // Samples in the 1 us bucket [us, us + 1) (0 outside the histogram), for plots.
  std::uint32_t bucket(int us) const {
    return us >= 0 && us < kBuckets ? buckets_[static_cast<std::size_t>(us)] : 0;
  }
  // "min 3.1 avg 12.4 p99 40 p99.9 81 max 120 us (n=...)"
  std::string summary() const;
  // cyclictest's histogram text: one "<usec> <count>" line per non-empty bucket.
  std::string cyclictestText() const;

 private:
  std::array<std::uint32_t, kBuckets> buckets_{};
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  Nanos min_{0}, max_{0};
  long double sum_ns_ = 0;
};

}  // namespace procam::sched
