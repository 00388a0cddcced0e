#pragma once
// A task's run times, from microseconds to minutes, in logarithmic buckets: p50 and p99 to
// within 2.3 % (100 buckets a decade) in a fixed 6 KiB, so the executive keeps one per task
// without allocating while it runs.
#include <array>
#include <cstdint>

#include "sched/time.hpp"

namespace procam::sched {

class RunTimeHistogram {
 public:
  // Bucket 0 holds runs under 1 us; bucket b >= 1 holds [10^((b-1)/100), 10^(b/100)) us; the
  // last one everything from 10^8 us (100 s) on.
  static constexpr int kPerDecade = 100;
  static constexpr int kBuckets = 8 * kPerDecade + 2;

  void add(Nanos run);
  void merge(const RunTimeHistogram& other);

  std::uint64_t count() const { return count_; }
  // The upper bound of the bucket at or below which the fraction q of runs lie (q in 0..1),
  // capped by the longest run; 0 without runs.
  double percentileUs(double q) const;
  double maxUs() const { return toMicros(max_); }

 private:
  std::array<std::uint32_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  Nanos max_{0};
};

}  // namespace procam::sched
