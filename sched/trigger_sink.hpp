#pragma once
// Where the executive's camera triggers go: the GPIO trigger driver on a unit, a recording sink in
// tests, the simulated camera in the simulated office. Each event says whether the capture it
// starts may be used (I8): a trigger fired later than its slack is tagged invalid with the reason.
#include <cstdint>
#include <string_view>
#include <vector>

#include "sched/slot_plan.hpp"
#include "sched/time.hpp"

namespace procam::sched {

enum class InvalidReason : std::uint8_t {
  None,
  LateTrigger,   // fired after its slack: the exposure may leave the slot
  FrameSkipped,  // the executive woke after the whole frame had passed
};

std::string_view reasonName(InvalidReason reason);

struct TriggerEvent {
  std::int64_t frame = 0;
  int slot = 0;
  int camera = 0;
  int projector = 0;
  SlotRole role = SlotRole::Dark;
  int pattern = -1;
  TimePoint scheduled{};
  TimePoint fired{};
  Nanos exposure{0};
  bool valid = true;
  InvalidReason reason = InvalidReason::None;
};

class TriggerSink {
 public:
  virtual ~TriggerSink() = default;
  // Called on the real-time thread: must not block or allocate.
  virtual void fire(const TriggerEvent& event) = 0;
};

// Keeps every event in memory reserved up front (tests and the simulated office).
class RecordingTriggerSink final : public TriggerSink {
 public:
  explicit RecordingTriggerSink(std::size_t reserve = 1 << 16) { events_.reserve(reserve); }
  void fire(const TriggerEvent& event) override {
    if (events_.size() < events_.capacity())
      events_.push_back(event);
    else
      ++overflow_;
  }
  const std::vector<TriggerEvent>& events() const { return events_; }
  std::uint64_t overflow() const { return overflow_; }
  void clear() { events_.clear(); }

 private:
  std::vector<TriggerEvent> events_;
  std::uint64_t overflow_ = 0;
};

// Frame-start edges from the projector (a GPIO input line on a unit). Non-blocking: returns the
// next edge that happened at or before `now`, oldest first, or nullopt.
class EdgeSource {
 public:
  virtual ~EdgeSource() = default;
  virtual bool nextEdge(TimePoint now, TimePoint* edge) = 0;
};

}  // namespace procam::sched
