#pragma once
// A console backend with fixed answers, for tests of the server's own rules (limits, binding,
// hardening) that need no simulated unit.
#include "firmware_host/console/console_backend.hpp"

namespace procam::console {

class StaticBackend final : public ConsoleBackend {
 public:
  ConsoleStatus status() override {
    ConsoleStatus s;
    s.unit = "bench";
    s.mode = "display";
    s.projectors = {"p"};
    s.cameras = {"c"};
    return s;
  }
  sched::SlotPlan plan() override { return {}; }
  double frameRateHz() override { return 60; }
  LatencyView latency() override { return {}; }
  std::vector<TaskView> tasks() override { return {}; }
  std::vector<CounterSample> counters() override { return {}; }
  std::vector<ResidualView> residuals() override { return {}; }
  std::optional<std::string> image(ImageKind, int) override { return std::string("PNG"); }
  std::expected<void, std::string> action(const ActionRequest&) override { return {}; }
};

}  // namespace procam::console
