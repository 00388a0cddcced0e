// procam timing: the executive's periodic wake on the monotonic clock, reported the way
// cyclictest reports it, so the two can be run back to back on the same machine (README).
#include <cstdio>
#include <fstream>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/duration.hpp"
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
  args.option("--period", "DURATION", "wake period", false, "694us")
      .option("--count", "N", "number of wakes", false, "10000")
      .flag("--fifo", "run under SCHED_FIFO (needs CAP_SYS_NICE; warns and continues without)")
      .option("--priority", "P", "SCHED_FIFO priority", false, "80")
      .option("--cpu", "K", "pin the thread to CPU K")
      .option("--histogram", "FILE", "also write the histogram in cyclictest's -h format");
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto period = cli::parseDuration("--period", *args.get("--period"));
  if (!period) {
    std::fprintf(stderr, "%s: %s\n", argv[0], period.error().c_str());
    return cli::kExitBadInput;
  }
  char* end = nullptr;
  const std::string count_text = *args.get("--count");
  const long long count = std::strtoll(count_text.c_str(), &end, 10);
  if (*end != '\0' || count < 1 || count > 1'000'000'000) {
    std::fprintf(stderr, "%s: --count '%s': expected a whole number from 1 to 1000000000\n",
                 argv[0], count_text.c_str());
    return cli::kExitBadInput;
  }
  sched::RealtimeOptions rt;
  rt.fifo = args.has("--fifo");
  rt.fifo_priority = std::atoi(args.get("--priority")->c_str());
  if (rt.fifo_priority < 1 || rt.fifo_priority > 98) {
    std::fprintf(stderr, "%s: --priority '%s': expected 1 to 98\n", argv[0],
                 args.get("--priority")->c_str());
    return cli::kExitBadInput;
  }
  if (auto cpu = args.get("--cpu")) {
    rt.cpu = std::atoi(cpu->c_str());
    if (rt.cpu < 0 || std::to_string(rt.cpu) != *cpu) {
      std::fprintf(stderr, "%s: --cpu '%s': expected a CPU number >= 0\n", argv[0], cpu->c_str());
      return cli::kExitBadInput;
    }
  }
  sched::RealtimeSession session;
  session.apply(rt);
  if (auto w = session.warningLine(); !w.empty()) std::fprintf(stderr, "%s\n", w.c_str());

  sched::MonotonicClock clock;
  sched::LatencyHistogram hist;
  const auto r = sched::runWakeLoop(clock, *period, count, hist);
  std::printf("policy: %s  interval: %.1f us  wakes: %lld\n",
              session.fifoActive() ? "fifo" : "other", sched::toMicros(*period),
              static_cast<long long>(r.wakes));
  std::printf("Min: %8.1f  Avg: %8.1f  P99: %8.1f  P99.9: %8.1f  Max: %8.1f  (us)\n", hist.minUs(),
              hist.averageUs(), hist.percentileUs(0.99), hist.percentileUs(0.999), hist.maxUs());
  std::printf(
      "slots missed: %lld (%.3f%% of %lld deadlines)\n", static_cast<long long>(r.missed_slots),
      100.0 * static_cast<double>(r.missed_slots) / static_cast<double>(r.wakes + r.missed_slots),
      static_cast<long long>(r.wakes + r.missed_slots));
  if (auto path = args.get("--histogram")) {
    if (auto w = vision::writeBytesAtomically(*path, hist.cyclictestText()); !w) {
      std::fprintf(stderr, "%s: --histogram '%s': cannot write the file: %s\n", argv[0],
                   path->c_str(), w.error().c_str());
      return cli::kExitFailure;
    }
  }
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("timing", "wake-latency statistics of the executive's loop (cyclictest-comparable)",
               procam::runTiming);
