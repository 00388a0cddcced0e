#pragma once
// The executive's EdgeSource on a GPIO edge input: the projector's frame-start line. Only rising
// edges count as frame starts (a falling edge, when the line was requested for both, is skipped).
// An edge stamped after `now` (possible only when the stamping clock runs ahead, as simulated
// latency can) is held until `now` reaches it, as EdgeSource requires.
#include <atomic>
#include <cstdint>
#include <memory>

#include "drivers/gpio.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::drivers {

class GpioEdgeSource final : public sched::EdgeSource {
 public:
  explicit GpioEdgeSource(std::unique_ptr<GpioEdgeInput> input);
  bool nextEdge(sched::TimePoint now, sched::TimePoint* edge) override;

  std::uint64_t edges() const { return edges_.load(std::memory_order_relaxed); }
  std::uint64_t errors() const { return errors_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<GpioEdgeInput> in_;
  bool held_ = false;
  sched::TimePoint held_at_{};
  std::atomic<std::uint64_t> edges_{0}, errors_{0};
};

}  // namespace procam::drivers
