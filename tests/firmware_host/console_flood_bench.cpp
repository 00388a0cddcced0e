// What a request flood costs the unit (issue 20): the simulated unit's frame rate, paced at 60
// frames a second as procamd --mode console runs it, idle, then under a flood of the console's
// heaviest reads from eight client addresses (as fast as they are answered: the rate limits let
// about 200 a second through, the rest get 429), then idle again. The argument is the HTTP
// threads' nice value: 19 (the console's default) against 0 (the unit's own priority), to show
// what the low priority buys. The flood's own threads run at nice 19: they stand in for another
// machine, whose CPU is not the unit's. A figure to report, not a test: no time is asserted.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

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
  std::atomic<long> served{0}, refused{0};
  std::vector<std::thread> threads;

  void start(int port, int clients) {
    for (int i = 0; i < clients; ++i)
      threads.emplace_back([this, port, i] {
        setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
        const std::string from = "127.0.50." + std::to_string(i + 1);
        const char* paths[] = {"/api/plan", "/api/status", "/api/image/capture/0", "/api/tasks"};
        int fd = -1;
        for (long n = 0; !stop; ++n) {
          if (fd < 0) fd = wire::connectFrom(port, from, 2000);
          if (fd < 0) continue;
          const auto a = wire::sendAll(fd, wire::getRequest(port, paths[n % 4]))
                             ? wire::readAnswer(fd)
                             : wire::RawAnswer{};
          if (a.status == 200) ++served;
          if (a.status == 429) ++refused;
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
  auto server = ConsoleServer::start(*unit.console, o);
  if (!server) return state.SkipWithError(server.error().c_str());
  while (unit.console->composedFrames() < 120u * projectors)  // warmed up
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  constexpr double kWindow = 12;  // seconds
  for (auto _ : state) {
    const double idle_before = frameRate(*unit.console, projectors, kWindow);
    Flood flood;
    flood.start((*server)->port(), 8);
    const double flooded = frameRate(*unit.console, projectors, kWindow);
    flood.end();
    const double idle_after = frameRate(*unit.console, projectors, kWindow);
    const double idle = (idle_before + idle_after) / 2;
    state.counters["fps_idle_before"] = idle_before;
    state.counters["fps_flood"] = flooded;
    state.counters["fps_idle_after"] = idle_after;
    state.counters["flood_vs_idle_pct"] = (flooded / idle - 1) * 100;
    state.counters["served_per_s"] = static_cast<double>(flood.served) / kWindow;
    state.counters["refused_per_s"] = static_cast<double>(flood.refused) / kWindow;
  }
  (*server)->stop();
  unit.console->stop();
}
BENCHMARK(BM_FrameRateUnderFlood)
    ->ArgName("http_nice")
    ->Arg(19)
    ->Arg(0)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace procam::console
