// procam timing: the executive's periodic wake on the monotonic clock, reported the way
// cyclictest reports it, so the two can be run back to back on the same machine (README).
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/realtime.hpp"
#include "sched/wake_loop.hpp"
#include "vision/atomic_file.hpp"

namespace procam {
namespace {

int runTiming(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Runs the executive's wake loop on CLOCK_MONOTONIC with absolute deadlines "
                      "and prints wake-latency statistics comparable with cyclictest's, plus the "
                      "number of slots missed (deadlines that passed while the thread was late).");
  sched::Nanos period{};
  long long count = 0;
  sched::RealtimeOptions rt;
  std::optional<std::string> histogram;
  args.option("--period", "DURATION", "wake period", period, cli::parseDuration,
              cli::byDefault("694us"))
      .option("--count", "N", "number of wakes", count, cli::whole(1LL, 1'000'000'000LL),
              cli::byDefault("10000"))
      .flag("--fifo", "run under SCHED_FIFO (needs CAP_SYS_NICE; warns and continues without)",
            rt.fifo)
      .option("--priority", "P", "SCHED_FIFO priority", rt.fifo_priority,
              cli::whole(1, 98, "1 to 98"), cli::byDefault("80"))
      .option("--cpu", "K", "pin the thread to CPU K", rt.cpu,
              cli::whole(0, std::numeric_limits<int>::max(), "a CPU number >= 0"))
      .option("--histogram", "FILE", "also write the histogram in cyclictest's -h format",
              histogram);
  if (auto rc = args.parse(argc, argv)) return *rc;
  sched::RealtimeSession session;
  session.apply(rt);
  if (auto w = session.warningLine(); !w.empty()) std::fprintf(stderr, "%s\n", w.c_str());

  sched::MonotonicClock clock;
  sched::LatencyHistogram hist;
  const auto r = sched::runWakeLoop(clock, period, count, hist);
  std::printf("policy: %s  interval: %.1f us  wakes: %lld\n",
              session.fifoActive() ? "fifo" : "other", sched::toMicros(period),
              static_cast<long long>(r.wakes));
  std::printf("Min: %8.1f  Avg: %8.1f  P99: %8.1f  P99.9: %8.1f  Max: %8.1f  (us)\n", hist.minUs(),
              hist.averageUs(), hist.percentileUs(0.99), hist.percentileUs(0.999), hist.maxUs());
  std::printf(
      "slots missed: %lld (%.3f%% of %lld deadlines)\n", static_cast<long long>(r.missed_slots),
      100.0 * static_cast<double>(r.missed_slots) / static_cast<double>(r.wakes + r.missed_slots),
      static_cast<long long>(r.wakes + r.missed_slots));
  if (histogram) {
    if (auto w = vision::writeBytesAtomically(*histogram, hist.cyclictestText()); !w) {
      std::fprintf(stderr, "%s: --histogram '%s': cannot write the file: %s\n", argv[0],
                   histogram->c_str(), w.error().c_str());
      return cli::kExitFailure;
    }
  }
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("timing", "wake-latency statistics of the executive's loop (cyclictest-comparable)",
               procam::runTiming);
