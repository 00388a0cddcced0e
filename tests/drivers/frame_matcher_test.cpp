// Frames matched to triggers by time: drops, duplicates, strays, late triggers and jitter.
#include <gtest/gtest.h>

#include <random>

#include "drivers/frame_matcher.hpp"

namespace procam::drivers {
namespace {

using sched::Nanos;
using sched::TimePoint;

constexpr Nanos kFrame(16'666'667);

sched::TriggerEvent trig(std::int64_t frame, int pattern, bool valid = true) {
  sched::TriggerEvent e;
  e.frame = frame;
  e.slot = 6;
  e.camera = 0;
  e.role = sched::SlotRole::Pattern;
  e.pattern = pattern;
  e.scheduled = e.fired = sched::atNanos(1'000'000) + kFrame * frame + Nanos(4'166'667);
  e.exposure = Nanos(400'000);
  e.valid = valid;
  if (!valid) e.reason = sched::InvalidReason::LateTrigger;
  return e;
}

CapturedFrame frameAt(TimePoint t, TimestampSource src = TimestampSource::StartOfExposure,
                      std::uint32_t seq = 0, std::uint32_t dropped = 0) {
  CapturedFrame f;
  f.timestamp = t;
  f.source = src;
  f.monotonic = true;
  f.sequence = seq;
  f.dropped_before = dropped;
  return f;
}

MatchConfig config() {
  MatchConfig c;
  c.latency_min = Nanos(8'000);
  c.latency_max = Nanos(20'000);
  c.tolerance = Nanos(30'000);
  c.exposure = Nanos(400'000);
  c.readout = Nanos(5'000'000);
  return c;
}

TEST(FrameMatcher, MatchesUnderJitterDropsAndDuplicates) {
  FrameMatcher m(0, config());
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> jitter(-25'000, 25'000);
  int expect_matched = 0;
  std::uint32_t seq = 0;
  for (int f = 0; f < 200; ++f) {
    const auto t = trig(f, f % 10);
    m.addTrigger(t);
    sched::TriggerEvent other = t;
    other.camera = 1;  // another camera's trigger: ignored
    m.addTrigger(other);
    if (f % 17 == 5) {
      ++seq;  // the camera lost this frame
      continue;
    }
    const TimePoint start = t.fired + Nanos(14'000) + Nanos(jitter(rng));
    const std::uint32_t dropped = (f % 17 == 6) ? 1 : 0;
    MatchResult r = m.match(frameAt(start, TimestampSource::StartOfExposure, seq++, dropped));
    ASSERT_EQ(r.outcome, MatchOutcome::Matched) << "frame " << f;
    EXPECT_EQ(r.trigger.frame, f);
    EXPECT_EQ(r.trigger.pattern, f % 10);
    ++expect_matched;
    if (f % 23 == 3) {
      // The same exposure reported twice: the second copy is never a capture.
      MatchResult d = m.match(frameAt(start + Nanos(1'000)));
      EXPECT_EQ(d.outcome, MatchOutcome::Duplicate);
      EXPECT_FALSE(d.valid());
    }
  }
  m.expire(trig(199, 0).fired + kFrame, Nanos(0));
  const MatchCounters& c = m.counters();
  EXPECT_EQ(c.matched, static_cast<std::uint64_t>(expect_matched));
  EXPECT_EQ(c.missed, 12u);          // frames 5, 22, ... 192 never came
  EXPECT_EQ(c.sequence_drops, 12u);  // and the camera said so
  EXPECT_EQ(c.duplicates, 8u);       // 3, 26, ... 187 but not 141, a lost frame
  EXPECT_EQ(m.pending(), 0u);
}

TEST(FrameMatcher, StrayFrameBetweenTriggersIsNeverACapture) {
  FrameMatcher m(0, config());
  m.addTrigger(trig(0, 0));
  m.addTrigger(trig(1, 1));
  const MatchResult r = m.match(frameAt(trig(0, 0).fired + Nanos(3'000'000)));
  EXPECT_EQ(r.outcome, MatchOutcome::NoTrigger);
  EXPECT_FALSE(r.valid());
  EXPECT_TRUE(m.match(frameAt(trig(1, 1).fired + Nanos(10'000))).valid());
  EXPECT_EQ(m.counters().missed, 1u);  // trigger 0's window passed with no frame
}

TEST(FrameMatcher, LateTriggerMakesAnInvalidCapture) {
  FrameMatcher m(0, config());
  m.addTrigger(trig(0, 3, /*valid=*/false));
  const MatchResult r = m.match(frameAt(trig(0, 3).fired + Nanos(10'000)));
  EXPECT_EQ(r.outcome, MatchOutcome::LateTrigger);
  EXPECT_FALSE(r.valid());
  EXPECT_EQ(r.trigger.pattern, 3);
}

TEST(FrameMatcher, EndOfFrameStampsAreMovedBackByExposureAndReadout) {
  FrameMatcher m(0, config());
  const auto t = trig(0, 2);
  m.addTrigger(t);
  const TimePoint eof = t.fired + Nanos(12'000) + Nanos(400'000) + Nanos(5'000'000);
  const MatchResult r = m.match(frameAt(eof, TimestampSource::EndOfFrame));
  EXPECT_EQ(r.outcome, MatchOutcome::Matched);
  EXPECT_EQ(r.error, Nanos(12'000 - 14'000));
  // Taken as a start-of-exposure stamp it would match nothing.
  FrameMatcher m2(0, config());
  m2.addTrigger(t);
  EXPECT_EQ(m2.match(frameAt(eof)).outcome, MatchOutcome::NoTrigger);
}

TEST(FrameMatcher, OverlappingWindowsAreAmbiguous) {
  MatchConfig c = config();
  c.tolerance = Nanos(600'000);
  FrameMatcher m(0, c);
  auto a = trig(0, 0);
  auto b = a;
  b.fired = a.fired + Nanos(694'444);  // the next slot
  m.addTrigger(a);
  m.addTrigger(b);
  EXPECT_EQ(m.match(frameAt(a.fired + Nanos(400'000))).outcome, MatchOutcome::Ambiguous);
}

TEST(FrameMatcher, OtherClockAndCorruptFramesAreRefused) {
  FrameMatcher m(0, config());
  m.addTrigger(trig(0, 0));
  CapturedFrame f = frameAt(trig(0, 0).fired + Nanos(10'000));
  f.monotonic = false;
  EXPECT_EQ(m.match(f).outcome, MatchOutcome::NotMonotonic);
  f.monotonic = true;
  f.corrupt = true;
  EXPECT_EQ(m.match(f).outcome, MatchOutcome::Corrupt);
  f.corrupt = false;
  EXPECT_TRUE(m.match(f).valid());  // the trigger was still free
}

}  // namespace
}  // namespace procam::drivers
