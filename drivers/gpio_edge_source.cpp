#include "drivers/gpio_edge_source.hpp"

namespace procam::drivers {

GpioEdgeSource::GpioEdgeSource(std::unique_ptr<GpioEdgeInput> input) : in_(std::move(input)) {}

bool GpioEdgeSource::nextEdge(sched::TimePoint now, sched::TimePoint* edge) {
  if (!held_) {
    while (true) {
      GpioEdge e;
      auto got = in_->poll(&e);
      if (!got) {
        errors_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
      if (!*got) return false;
      if (!e.rising) continue;
      held_ = true;
      held_at_ = e.timestamp;
      break;
    }
  }
  if (held_at_ > now) return false;
  held_ = false;
  *edge = held_at_;
  edges_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

}  // namespace procam::drivers
