// What the console costs the unit: the diagnostics task's feed update (a copy of the executive's
// statistics, histogram included), the plan document, and one API read over loopback.
#include <benchmark/benchmark.h>
#include <httplib.h>

#include "firmware_host/console/console_json.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/executive_feed.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"

namespace procam::console {
namespace {

// The simulated unit and its console (the console borrows the unit: both kept together).
struct BenchUnit {
  std::unique_ptr<unit::SimUnit> sim;
  std::unique_ptr<SimUnitConsole> console;
  SimUnitConsole* operator->() { return console.get(); }
  SimUnitConsole& operator*() { return *console; }
};

BenchUnit makeUnit() {
  const std::string src = PROCAM_SOURCE_ROOT;
  auto sim = unit::SimUnit::create(src + "/hw/units/default.yaml",
                                   src + "/hw/installations/office1998.yaml");
  if (!sim) std::abort();
  BenchUnit b{std::move(*sim), nullptr};
  auto u = SimUnitConsole::create(*b.sim);
  if (!u) std::abort();
  b.console = std::move(*u);
  return b;
}

void BM_FeedUpdate(benchmark::State& state) {
  sched::ExecutiveStats s;
  for (int i = 0; i < 20'000; ++i) s.wake.add(sched::Nanos((i * 7919) % 200'000));
  s.tasks.resize(7);
  ExecutiveConsoleFeed feed;
  std::int64_t t = 0;
  for (auto _ : state) {
    s.frames += 30;
    feed.update(s, sched::atNanos(t += 500'000'000));
  }
}
BENCHMARK(BM_FeedUpdate);

void BM_PlanJson(benchmark::State& state) {
  auto unit = makeUnit();
  const auto plan = unit->plan();
  std::size_t bytes = 0;
  for (auto _ : state) bytes = planJson(plan, 60).dump().size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_PlanJson)->Unit(benchmark::kMillisecond);

void BM_StatusOverLoopback(benchmark::State& state) {
  auto unit = makeUnit();
  ServerOptions o;
  o.port = 0;
  o.rate_per_s = 1e9;
  o.burst = 1e9;
  o.global_rate_per_s = 1e9;
  o.global_burst = 1e9;
  auto server = ConsoleServer::start(*unit, o);
  if (!server) std::abort();
  httplib::Client c("127.0.0.1", (*server)->port());
  c.set_keep_alive(true);
  c.set_tcp_nodelay(true);
  for (auto _ : state) {
    auto r = c.Get("/api/status");
    if (!r || r->status != 200) state.SkipWithError("request failed");
  }
}
BENCHMARK(BM_StatusOverLoopback)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace procam::console
