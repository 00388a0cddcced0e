#include "firmware_host/unit/capture_match.hpp"

namespace procam::unit {
namespace {

constexpr const char* kNotLocked = "frame lock not locked";

}  // namespace

std::string_view matchOutcomeReason(drivers::MatchOutcome o) {
  switch (o) {
    case drivers::MatchOutcome::Matched:
      return "";
    case drivers::MatchOutcome::LateTrigger:
      return "late trigger";
    case drivers::MatchOutcome::NoTrigger:
      return "no trigger";
    case drivers::MatchOutcome::Duplicate:
      return "duplicate frame";
    case drivers::MatchOutcome::Ambiguous:
      return "ambiguous trigger";
    case drivers::MatchOutcome::NotMonotonic:
      return "timestamp not monotonic";
    case drivers::MatchOutcome::Corrupt:
      return "corrupt frame";
  }
  return "unknown";
}

MatchedCapture toMatchedCapture(int camera, const drivers::MatchResult& m,
                                const drivers::CapturedFrame& frame, sched::Nanos exposure,
                                std::int64_t base, const LockMarks& marks) {
  MatchedCapture mc;
  mc.camera = camera;
  mc.exposure_start = frame.timestamp;
  mc.exposure = exposure;
  const bool has_trigger = m.outcome != drivers::MatchOutcome::NoTrigger &&
                           m.outcome != drivers::MatchOutcome::NotMonotonic &&
                           m.outcome != drivers::MatchOutcome::Corrupt;
  if (has_trigger) {
    mc.projector = m.trigger.projector;
    mc.frame = base + m.trigger.frame;
    mc.slot = m.trigger.slot;
    mc.role = m.trigger.role;
    mc.pattern = m.trigger.pattern;
  }
  mc.valid = m.valid();
  mc.reason = matchOutcomeReason(m.outcome);
  if (mc.valid && !marks.locked(m.trigger.frame)) {
    mc.valid = false;
    mc.reason = kNotLocked;
  }
  return mc;
}

void countCapture(const MatchedCapture& capture, const drivers::MatchResult& match,
                  UnitStats& stats) {
  ++stats.captures;
  if (capture.valid)
    ++stats.captures_valid;
  else if (capture.reason == kNotLocked)
    ++stats.invalid_unlocked;
  else if (match.outcome == drivers::MatchOutcome::LateTrigger)
    ++stats.invalid_late;
  else
    ++stats.invalid_unmatched;
}

}  // namespace procam::unit
