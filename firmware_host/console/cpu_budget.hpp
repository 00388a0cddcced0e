#pragma once
// The console's CPU share (issue 20): a token bucket of CPU seconds that the HTTP threads draw
// on for the CPU time they spend (each answer's, measured on the thread that made it, and the
// I/O thread's own). While it is empty, requests get a ready-made 503 instead of an answer, so
// however many requests arrive within the rate limits, the console uses at most its share of a
// CPU on average: the unit keeps the rest even where a low priority cannot keep it (a second
// virtual CPU that shares a core, caches, memory bandwidth). Thread-safe.
#include <cstdint>
#include <mutex>

namespace procam::console {

class CpuBudget {
 public:
  // `share`: CPU seconds a second (0.1: a tenth of one CPU); `burst`: CPU seconds at once.
  CpuBudget(double share, double burst) : share_(share), burst_(burst), tokens_(burst) {}
  // Whether there is CPU left at `now_ns` (a monotonic clock).
  bool available(std::int64_t now_ns);
  void spend(double cpu_seconds);
  // CPU seconds this thread has used (CLOCK_THREAD_CPUTIME_ID).
  static double threadCpuSeconds();

 private:
  std::mutex mu_;
  double share_, burst_, tokens_;
  std::int64_t last_ns_ = -1;
};

}  // namespace procam::console
