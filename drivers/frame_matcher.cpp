#include "drivers/frame_matcher.hpp"

namespace procam::drivers {

std::string_view matchOutcomeName(MatchOutcome o) {
  switch (o) {
    case MatchOutcome::Matched:
      return "matched";
    case MatchOutcome::LateTrigger:
      return "late trigger";
    case MatchOutcome::NoTrigger:
      return "no trigger";
    case MatchOutcome::Duplicate:
      return "duplicate";
    case MatchOutcome::Ambiguous:
      return "ambiguous";
    case MatchOutcome::NotMonotonic:
      return "not monotonic";
    case MatchOutcome::Corrupt:
      return "corrupt";
  }
  return "?";
}

FrameMatcher::FrameMatcher(int camera, MatchConfig config) : camera_(camera), cfg_(config) {}

sched::TimePoint FrameMatcher::windowStart(const sched::TriggerEvent& e) const {
  return e.fired + cfg_.latency_min - cfg_.tolerance;
}
sched::TimePoint FrameMatcher::windowEnd(const sched::TriggerEvent& e) const {
  return e.fired + cfg_.latency_max + cfg_.tolerance;
}

void FrameMatcher::addTrigger(const sched::TriggerEvent& event) {
  if (event.camera != camera_) return;
  pending_.push_back(Pending{event, false});
}

MatchResult FrameMatcher::match(const CapturedFrame& frame) {
  counters_.sequence_drops += frame.dropped_before;
  MatchResult r;
  if (frame.corrupt) {
    ++counters_.corrupt;
    r.outcome = MatchOutcome::Corrupt;
    return r;
  }
  if (!frame.monotonic) {
    ++counters_.not_monotonic;
    r.outcome = MatchOutcome::NotMonotonic;
    return r;
  }
  sched::TimePoint start = frame.timestamp;
  if (frame.source == TimestampSource::EndOfFrame) start -= cfg_.exposure + cfg_.readout;
  // Triggers whose window closed before this exposure began can no longer get a frame: frames
  // arrive in exposure order.
  while (!pending_.empty() && windowEnd(pending_.front().event) < start) {
    if (!pending_.front().taken) ++counters_.missed;
    pending_.pop_front();
  }
  Pending* hit = nullptr;
  int hits = 0;
  for (Pending& p : pending_) {
    if (windowStart(p.event) > start) break;  // later triggers fired after this exposure began
    if (start <= windowEnd(p.event)) {
      ++hits;
      if (hit == nullptr) hit = &p;
    }
  }
  if (hit == nullptr) {
    ++counters_.unmatched;
    r.outcome = MatchOutcome::NoTrigger;
    return r;
  }
  r.trigger = hit->event;
  const sched::TimePoint mid = hit->event.fired + (cfg_.latency_min + cfg_.latency_max) / 2;
  r.error = start - mid;
  if (hits > 1) {
    ++counters_.ambiguous;
    r.outcome = MatchOutcome::Ambiguous;
    return r;
  }
  if (hit->taken) {
    ++counters_.duplicates;
    r.outcome = MatchOutcome::Duplicate;
    return r;
  }
  hit->taken = true;
  if (!hit->event.valid) {
    ++counters_.late;
    r.outcome = MatchOutcome::LateTrigger;
    return r;
  }
  ++counters_.matched;
  r.outcome = MatchOutcome::Matched;
  return r;
}

void FrameMatcher::expire(sched::TimePoint now, sched::Nanos grace) {
  while (!pending_.empty() && windowEnd(pending_.front().event) + grace < now) {
    if (!pending_.front().taken) ++counters_.missed;
    pending_.pop_front();
  }
}

}  // namespace procam::drivers
