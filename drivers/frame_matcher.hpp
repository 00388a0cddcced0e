#pragma once
// Matches one camera's captured frames to the triggers that made them, by time on the unit clock
// (DESIGN.md "One frame, as data", step 2). From a frame's timestamp the matcher estimates when
// its exposure began (the stamp itself for start-of-exposure stamps; the stamp minus exposure and
// readout for end-of-frame stamps); the trigger whose window [fired + latency_min - tolerance,
// fired + latency_max + tolerance] holds that estimate made it. A frame is a valid capture only
// when exactly one trigger claims it, that trigger was valid, and no earlier frame took it; an
// unmatched frame is never a pattern capture. Triggers whose window passes with no frame are
// missed captures (drops).
#include <cstdint>
#include <deque>
#include <string_view>

#include "drivers/camera.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::drivers {

struct MatchConfig {
  sched::Nanos latency_min{0};  // trigger edge to exposure start
  sched::Nanos latency_max{0};
  sched::Nanos tolerance{50'000};  // timestamp jitter allowed either side
  sched::Nanos exposure{0};        // for end-of-frame stamps
  sched::Nanos readout{0};
};

enum class MatchOutcome : std::uint8_t {
  Matched,       // valid capture of trigger.role / trigger.pattern
  LateTrigger,   // matched, but the trigger was late: invalid (I8)
  NoTrigger,     // no trigger window holds it: invalid
  Duplicate,     // its trigger already has a frame: invalid
  Ambiguous,     // two triggers' windows hold it: invalid
  NotMonotonic,  // stamped on another clock: cannot be matched
  Corrupt,       // the device flagged the buffer
};
std::string_view matchOutcomeName(MatchOutcome o);

struct MatchResult {
  MatchOutcome outcome = MatchOutcome::NoTrigger;
  sched::TriggerEvent trigger;  // meaningful unless NoTrigger / NotMonotonic / Corrupt
  sched::Nanos error{0};        // estimated exposure start minus the window's middle
  bool valid() const { return outcome == MatchOutcome::Matched; }
};

struct MatchCounters {
  std::uint64_t matched = 0, late = 0, unmatched = 0, duplicates = 0, ambiguous = 0;
  std::uint64_t not_monotonic = 0, corrupt = 0;
  std::uint64_t missed = 0;          // triggers whose window passed with no frame
  std::uint64_t sequence_drops = 0;  // frames the camera says it lost
};

class FrameMatcher {
 public:
  FrameMatcher(int camera, MatchConfig config);

  // Triggers in the order they fired; events for other cameras are ignored.
  void addTrigger(const sched::TriggerEvent& event);
  MatchResult match(const CapturedFrame& frame);
  // Counts as missed the triggers whose window closed before `now` minus `grace` without a frame.
  void expire(sched::TimePoint now, sched::Nanos grace);

  const MatchCounters& counters() const { return counters_; }
  std::size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    sched::TriggerEvent event;
    bool taken = false;
  };
  sched::TimePoint windowStart(const sched::TriggerEvent& e) const;
  sched::TimePoint windowEnd(const sched::TriggerEvent& e) const;

  int camera_;
  MatchConfig cfg_;
  std::deque<Pending> pending_;  // oldest first
  MatchCounters counters_;
};

}  // namespace procam::drivers
