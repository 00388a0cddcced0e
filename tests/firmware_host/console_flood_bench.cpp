// What a request flood costs the unit (issue 20): the simulated unit's frame rate, paced at 60
// frames a second as procamd --mode console runs it, idle, then under a flood of the console's
// heaviest reads from eight client addresses, 200 a second together (the console's global rate
// limit: a flood within the limits), in turns. The arguments are the HTTP threads'
// nice value and their CPU share (cpu_budget.hpp): the console's defaults (19 and a tenth of a
// CPU) against the priority alone and neither, to show what each buys. The flood's own threads
// run at nice 19: they stand in for another machine, whose CPU is not the unit's. A figure to
// report, not a test: no time is asserted.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "firmware_host/console/console_server.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"
#include "tests/firmware_host/console_socket_client.hpp"

namespace procam::console {
namespace {

using Clock = std::chrono::steady_clock;

struct BenchUnit {
  std::unique_ptr<unit::SimUnit> sim;
  std::unique_ptr<SimUnitConsole> console;
};

BenchUnit makeUnit() {
  const std::string src = PROCAM_SOURCE_ROOT;
  auto sim = unit::SimUnit::create(src + "/hw/units/default.yaml",
                                   src + "/hw/installations/office1998.yaml");
  if (!sim) std::abort();
  BenchUnit b{std::move(*sim), nullptr};
  SimUnitConsoleOptions o;
  o.pace = std::chrono::microseconds(16667);  // as procamd --mode console
  auto u = SimUnitConsole::create(*b.sim, o);
  if (!u) std::abort();
  b.console = std::move(*u);
  return b;
}

// Frames a second over about `seconds`, timed from one frame to another (composedFrames counts
// every projector's frame).
double frameRate(const SimUnitConsole& c, int projectors, double seconds) {
  auto edge = [&] {
    const auto n = c.composedFrames();
    while (c.composedFrames() == n) std::this_thread::sleep_for(std::chrono::microseconds(200));
    return std::pair{c.composedFrames(), Clock::now()};
  };
  const auto [f0, t0] = edge();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const auto [f1, t1] = edge();
  return static_cast<double>(f1 - f0) / projectors / std::chrono::duration<double>(t1 - t0).count();
}

struct Flood {
  std::atomic<bool> stop{false};
  std::atomic<long> served{0}, refused{0}, busy{0};
  std::vector<std::thread> threads;

  void start(int port, int clients) {
    for (int i = 0; i < clients; ++i)
      threads.emplace_back([this, port, i] {
        setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
        const std::string from = "127.0.50." + std::to_string(i + 1);
        const char* paths[] = {"/api/plan", "/api/status", "/api/image/capture/0", "/api/tasks"};
        int fd = -1;
        // Each client at 25 requests a second: 200 a second together, the console's global
        // rate limit, and half of each client's own: a flood within the limits.
        const auto begin = Clock::now();
        for (long n = 0; !stop; ++n) {
          std::this_thread::sleep_until(begin + n * std::chrono::milliseconds(40));
          if (fd < 0) fd = wire::connectFrom(port, from, 2000);
          if (fd < 0) continue;
          const auto a = wire::sendAll(fd, wire::getRequest(port, paths[n % 4]))
                             ? wire::readAnswer(fd)
                             : wire::RawAnswer{};
          if (a.status == 200) ++served;
          if (a.status == 429) ++refused;
          if (a.status == 503) ++busy;
          if (a.status == 0 || a.head.find("Connection: close") != std::string::npos) {
            ::close(fd);
            fd = -1;
          }
        }
        if (fd >= 0) ::close(fd);
      });
  }
  void end() {
    stop = true;
    for (auto& t : threads) t.join();
  }
};

void BM_FrameRateUnderFlood(benchmark::State& state) {
  BenchUnit unit = makeUnit();
  const int projectors = static_cast<int>(unit.console->status().projectors.size());
  unit.console->start();
  ServerOptions o;
  o.port = 0;
  o.thread_nice = static_cast<int>(state.range(0));
  o.cpu_share = static_cast<double>(state.range(1)) / 100;
  auto server = ConsoleServer::start(*unit.console, o);
  if (!server) return state.SkipWithError(server.error().c_str());
  while (unit.console->composedFrames() < 120u * projectors)  // warmed up
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // Idle and flooded windows taken in turns, so that a change in the machine's other load (a
  // shared VM) falls on both alike; the figure is the median of the pairs' ratios.
  constexpr double kWindow = 6;  // seconds
  constexpr int kPairs = 6;
  for (auto _ : state) {
    std::vector<double> idle, flooded, ratio;
    long served = 0, refused = 0, busy = 0;
    for (int pair = 0; pair < kPairs; ++pair) {
      idle.push_back(frameRate(*unit.console, projectors, kWindow));
      Flood flood;
      flood.start((*server)->port(), 8);
      flooded.push_back(frameRate(*unit.console, projectors, kWindow));
      flood.end();
      served += flood.served;
      refused += flood.refused;
      busy += flood.busy;
      ratio.push_back(flooded.back() / idle.back());
    }
    auto mean = [](const std::vector<double>& v) {
      double sum = 0;
      for (double x : v) sum += x;
      return sum / static_cast<double>(v.size());
    };
    std::sort(ratio.begin(), ratio.end());
    state.counters["fps_idle"] = mean(idle);
    state.counters["fps_flood"] = mean(flooded);
    state.counters["flood_vs_idle_pct"] =
        ((ratio[kPairs / 2 - 1] + ratio[kPairs / 2]) / 2 - 1) * 100;
    state.counters["worst_pair_pct"] = (ratio.front() - 1) * 100;
    state.counters["best_pair_pct"] = (ratio.back() - 1) * 100;
    state.counters["served_per_s"] = static_cast<double>(served) / (kWindow * kPairs);
    state.counters["refused_per_s"] = static_cast<double>(refused) / (kWindow * kPairs);
    state.counters["busy_per_s"] = static_cast<double>(busy) / (kWindow * kPairs);
  }
  (*server)->stop();
  unit.console->stop();
}
BENCHMARK(BM_FrameRateUnderFlood)
    ->ArgNames({"http_nice", "cpu_share_pct"})
    ->Args({19, 10})    // the console's defaults
    ->Args({19, 1000})  // the priority alone (a share of ten CPUs is no limit)
    ->Args({0, 1000})   // neither
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace procam::console
