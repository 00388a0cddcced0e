#include "sched/wake_latency.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace procam::sched {

RandomWakeLatency::RandomWakeLatency(std::uint64_t seed, Nanos base, Nanos tail_mean, Nanos max)
    : rng_(seed), base_(base), tail_mean_(tail_mean), max_(max) {}

Nanos RandomWakeLatency::next() {
  const double tail = -static_cast<double>(tail_mean_.count()) * std::log1p(-rng_.uniform());
  const auto ns = base_.count() + static_cast<std::int64_t>(tail);
  return Nanos(std::min<std::int64_t>(ns, max_.count()));
}

HistogramWakeLatency::HistogramWakeLatency(std::vector<std::int64_t> bucket_us,
                                           std::vector<std::uint64_t> cumulative,
                                           std::uint64_t seed)
    : bucket_us_(std::move(bucket_us)), cumulative_(std::move(cumulative)), rng_(seed) {}

std::expected<HistogramWakeLatency, std::string> HistogramWakeLatency::fromText(
    const std::string& text, const std::string& name, std::uint64_t seed) {
  std::vector<std::int64_t> buckets;
  std::vector<std::uint64_t> cumulative;
  std::uint64_t total = 0;
  std::istringstream lines(text);
  std::string line;
  int line_no = 0;
  while (std::getline(lines, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    long long usec = -1;
    if (!(fields >> usec) || usec < 0) {
      return std::unexpected(name + ":" + std::to_string(line_no) + ": bucket '" + line +
                             "': expected '<usec> <count>...' with a non-negative usec");
    }
    std::uint64_t line_total = 0;
    long long count = 0;
    int columns = 0;
    while (fields >> count) {
      if (count < 0) {
        return std::unexpected(name + ":" + std::to_string(line_no) + ": count " +
                               std::to_string(count) + ": expected a non-negative count");
      }
      line_total += static_cast<std::uint64_t>(count);
      ++columns;
    }
    if (columns == 0 || !fields.eof()) {
      return std::unexpected(name + ":" + std::to_string(line_no) + ": line '" + line +
                             "': expected one or more integer counts after the usec bucket");
    }
    if (!buckets.empty() && usec <= buckets.back()) {
      return std::unexpected(name + ":" + std::to_string(line_no) + ": bucket " +
                             std::to_string(usec) + ": expected buckets in increasing order");
    }
    if (line_total == 0) continue;
    total += line_total;
    buckets.push_back(usec);
    cumulative.push_back(total);
  }
  if (total == 0) return std::unexpected(name + ": histogram has no samples (all counts zero)");
  return HistogramWakeLatency(std::move(buckets), std::move(cumulative), seed);
}

Nanos HistogramWakeLatency::next() {
  const std::uint64_t pick = rng_.next() % cumulative_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), pick);
  const auto i = static_cast<std::size_t>(it - cumulative_.begin());
  return std::chrono::microseconds(bucket_us_[i]);
}

}  // namespace procam::sched
