#include "sched/run_time_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace procam::sched {
namespace {

int bucketOf(Nanos run) {
  const double us = toMicros(run);
  if (!(us >= 1.0)) return 0;
  const int b = 1 + static_cast<int>(std::floor(std::log10(us) * RunTimeHistogram::kPerDecade));
  return std::min(b, RunTimeHistogram::kBuckets - 1);
}

double upperBoundUs(int bucket) {
  return std::pow(10.0, static_cast<double>(bucket) / RunTimeHistogram::kPerDecade);
}

}  // namespace

void RunTimeHistogram::add(Nanos run) {
  run = std::max(run, Nanos(0));
  ++buckets_[static_cast<std::size_t>(bucketOf(run))];
  ++count_;
  max_ = std::max(max_, run);
}

void RunTimeHistogram::merge(const RunTimeHistogram& o) {
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += o.buckets_[i];
  count_ += o.count_;
  max_ = std::max(max_, o.max_);
}

double RunTimeHistogram::percentileUs(double q) const {
  if (count_ == 0) return 0;
  const auto target = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<std::size_t>(b)];
    if (seen >= target) return std::min(upperBoundUs(b), maxUs());
  }
  return maxUs();
}

}  // namespace procam::sched
