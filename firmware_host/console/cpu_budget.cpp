#include "firmware_host/console/cpu_budget.hpp"

#include <time.h>

#include <algorithm>

namespace procam::console {

bool CpuBudget::available(std::int64_t now_ns) {
  std::lock_guard lock(mu_);
  if (last_ns_ >= 0 && now_ns > last_ns_)
    tokens_ = std::min(burst_, tokens_ + share_ * static_cast<double>(now_ns - last_ns_) / 1e9);
  last_ns_ = std::max(last_ns_, now_ns);
  return tokens_ > 0;
}

void CpuBudget::spend(double cpu_seconds) {
  std::lock_guard lock(mu_);
  // May go below zero: an answer that cost more than was left is paid for before the next.
  tokens_ -= cpu_seconds;
}

double CpuBudget::threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

}  // namespace procam::console
