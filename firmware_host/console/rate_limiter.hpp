#pragma once
// The console's request rate limit (issue 20): a token bucket per client and one for the whole
// server. The global bucket is what no spread of source addresses gets round (600 addresses in
// 127/8 each had a full bucket of their own before). The per-client table is bounded, and a full
// table never forgets a client that is being held back: room is made by dropping the least
// recently seen client whose bucket has refilled (dropping it loses nothing: a new bucket is a
// full one); when every client in the table is still drawing on its bucket, a new client is
// refused until one has refilled. Not thread-safe: the server calls it under its own lock.
#include <cstddef>
#include <cstdint>
#include <list>
#include <string>
#include <unordered_map>

namespace procam::console {

struct RateLimits {
  double client_rate_per_s = 50;   // sustained requests a second per client
  double client_burst = 200;       // requests a client may send at once (a page load is about 20)
  double global_rate_per_s = 200;  // sustained requests a second, all clients together
  double global_burst = 400;
  std::size_t max_clients = 1024;  // per-client buckets kept
};

class RateLimiter {
 public:
  enum class Verdict { kAllowed, kClientLimited, kGlobalLimited, kTooManyClients };

  explicit RateLimiter(RateLimits limits);
  // One request from `client` at `now_ns` (a monotonic clock). A refused request takes nothing
  // from either bucket.
  Verdict allow(const std::string& client, std::int64_t now_ns);
  std::size_t clients() const { return table_.size(); }
  const RateLimits& limits() const { return limits_; }

 private:
  struct Bucket {
    double tokens;
    std::int64_t last_ns;
  };
  struct Client {
    std::string key;
    Bucket bucket;
  };
  void refill(Bucket& b, double rate, double burst, std::int64_t now_ns) const;
  // Drops the least recently seen client whose bucket is full again; false when there is none.
  bool evictOne(std::int64_t now_ns);

  RateLimits limits_;
  Bucket global_;
  std::list<Client> lru_;  // most recently seen first
  std::unordered_map<std::string, std::list<Client>::iterator> table_;
};

}  // namespace procam::console
