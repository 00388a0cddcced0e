#include "sched/latency_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace procam::sched {

void LatencyHistogram::add(Nanos latency) {
  const Nanos l = std::max(latency, Nanos(0));
  const std::int64_t bucket = l.count() / 1000;
  if (bucket < kBuckets) {
    ++buckets_[static_cast<std::size_t>(bucket)];
  } else {
    ++overflow_;
  }
  if (count_ == 0 || l < min_) min_ = l;
  if (count_ == 0 || l > max_) max_ = l;
  ++count_;
  sum_ns_ += static_cast<long double>(l.count());
}

void LatencyHistogram::merge(const LatencyHistogram& o) {
  if (o.count_ == 0) return;
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += o.buckets_[i];
  overflow_ += o.overflow_;
  if (count_ == 0 || o.min_ < min_) min_ = o.min_;
  if (count_ == 0 || o.max_ > max_) max_ = o.max_;
  count_ += o.count_;
  sum_ns_ += o.sum_ns_;
}

double LatencyHistogram::averageUs() const {
  return count_ ? static_cast<double>(sum_ns_ / static_cast<long double>(count_)) / 1000.0 : 0;
}

double LatencyHistogram::percentileUs(double q) const {
  if (count_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < buckets_.size(); ++i) {
    seen += buckets_[i];
    // Bucket i holds [i, i+1) us; report its upper bound, capped by the true maximum.
    if (seen >= target && seen > 0) return std::min(static_cast<double>(i + 1), maxUs());
  }
  return maxUs();
}

std::string LatencyHistogram::summary() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "min %.1f avg %.1f p99 %.1f p99.9 %.1f max %.1f us (n=%llu)",
                minUs(), averageUs(), percentileUs(0.99), percentileUs(0.999), maxUs(),
                static_cast<unsigned long long>(count_));
  return buf;
}

std::string LatencyHistogram::cyclictestText() const {
  std::string out = "# Histogram\n";
  char line[64];
  for (std::size_t i = 0; i < buckets_.size(); ++i) {
    if (buckets_[i] == 0) continue;
    std::snprintf(line, sizeof line, "%06zu %06u\n", i, buckets_[i]);
    out += line;
  }
  std::snprintf(line, sizeof line, "# Histogram Overflows: %05llu\n",
                static_cast<unsigned long long>(overflow_));
  out += line;
  return out;
}

}  // namespace procam::sched
