#include "firmware_host/console/rate_limiter.hpp"

#include <algorithm>

namespace procam::console {

RateLimiter::RateLimiter(RateLimits limits)
    : limits_(limits), global_{limits.global_burst, INT64_MIN} {}

void RateLimiter::refill(Bucket& b, double rate, double burst, std::int64_t now_ns) const {
  if (b.last_ns == INT64_MIN || now_ns <= b.last_ns) {
    if (b.last_ns == INT64_MIN) b.last_ns = now_ns;
    return;
  }
  b.tokens = std::min(burst, b.tokens + rate * static_cast<double>(now_ns - b.last_ns) / 1e9);
  b.last_ns = now_ns;
}

bool RateLimiter::evictOne(std::int64_t now_ns) {
  // From the least recently seen: the first full bucket found is the oldest one that is full.
  for (auto it = lru_.rbegin(); it != lru_.rend(); ++it) {
    refill(it->bucket, limits_.client_rate_per_s, limits_.client_burst, now_ns);
    if (it->bucket.tokens >= limits_.client_burst) {
      table_.erase(it->key);
      lru_.erase(std::next(it).base());
      return true;
    }
  }
  return false;
}

RateLimiter::Verdict RateLimiter::allow(const std::string& client, std::int64_t now_ns) {
  refill(global_, limits_.global_rate_per_s, limits_.global_burst, now_ns);
  auto found = table_.find(client);
  if (found == table_.end()) {
    if (table_.size() >= limits_.max_clients && !evictOne(now_ns)) return Verdict::kTooManyClients;
    lru_.push_front({client, {limits_.client_burst, now_ns}});
    found = table_.emplace(client, lru_.begin()).first;
  } else {
    lru_.splice(lru_.begin(), lru_, found->second);
  }
  Bucket& mine = found->second->bucket;
  refill(mine, limits_.client_rate_per_s, limits_.client_burst, now_ns);
  if (mine.tokens < 1) return Verdict::kClientLimited;
  if (global_.tokens < 1) return Verdict::kGlobalLimited;
  mine.tokens -= 1;
  global_.tokens -= 1;
  return Verdict::kAllowed;
}

}  // namespace procam::console
