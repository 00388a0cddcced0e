// The projectors' frame clock and its frame-start edges: exact frame starts with a rate error,
// slot overlaps that add up, jittered edges that arrive in order and only once they happened,
// reproducible from the seed, and the executive's frame lock following them.
#include <gtest/gtest.h>

#include <cmath>

#include "hw/sim/sim_frame_edges.hpp"
#include "sched/frame_lock.hpp"

namespace procam::hw::sim {
namespace {

using sched::Nanos;

FrameClockSpec spec(double ppm, double phase_us) {
  FrameClockSpec s;
  s.rate_error_ppm = ppm;
  s.phase_us = phase_us;
  return s;
}

TEST(OfficeFrameEdges, FrameStartsCarryTheRateErrorWithoutDrift) {
  const ProjectorClock clock(spec(50, 1000));
  // 60 Hz nominal: 16,666,667 ns; 50 ppm fast-running period is 833.33 ns longer.
  EXPECT_EQ(clock.nominalPeriod(), Nanos(16'666'667));
  EXPECT_NEAR(clock.truePeriodNs(), 16'666'667 * 1.00005, 1e-6);
  EXPECT_EQ(sched::toNanos(clock.frameStart(0)), 1'000'000);
  // After one hour of frames the start is where f * P puts it, to the nanosecond.
  const std::int64_t f = 216'000;
  const double exact = 1e6 + static_cast<double>(f) * 16'666'667 * 1.00005;
  EXPECT_NEAR(static_cast<double>(sched::toNanos(clock.frameStart(f))), exact, 1.0);
  for (std::int64_t g : {std::int64_t{-3}, std::int64_t{0}, std::int64_t{7}, f}) {
    EXPECT_EQ(clock.frameAt(clock.frameStart(g)), g);
    EXPECT_EQ(clock.frameAt(clock.frameStart(g) - Nanos(1)), g - 1);
  }
  // Slots cut the true frame as I1 cuts the nominal one.
  const Nanos len = clock.frameStart(8) - clock.frameStart(7);
  EXPECT_EQ(clock.slotStart(7, 5) - clock.frameStart(7), Nanos(5 * len.count() / 24));
  const sched::FrameGrid g = clock.gridForFrame(7);
  EXPECT_EQ(g.slotStart(7, 5), clock.slotStart(7, 5));
}

TEST(OfficeFrameEdges, OverlapsOfAnExposureAddUpAndCrossFrames) {
  const ProjectorClock clock(spec(-20, 0));
  const sched::TimePoint start = clock.slotStart(3, 23) + Nanos(400'000);
  const Nanos exposure(700'000);
  const auto o = clock.overlaps(start, start + exposure);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].frame, 3);
  EXPECT_EQ(o[0].slot, 23);
  EXPECT_EQ(o[1].frame, 4);
  EXPECT_EQ(o[1].slot, 0);
  EXPECT_EQ(o[0].overlap, clock.frameStart(4) - start);
  EXPECT_EQ(o[0].overlap + o[1].overlap, exposure);
  EXPECT_TRUE(clock.overlaps(start, start).empty());
}

TEST(OfficeFrameEdges, EdgesArriveInOrderOnceTheyHappenedWithBoundedJitter) {
  const ProjectorClock clock(spec(35, 4321));
  const Nanos sd(3'000);
  SimFrameEdges edges(clock, sd, 42);
  sched::TimePoint edge{};
  // Frame 0 starts 4.3 ms after time 0: nothing before it.
  EXPECT_FALSE(edges.nextEdge(clock.frameStart(0) - Nanos(10 * sd.count()), &edge));
  double sum = 0, sum2 = 0;
  sched::TimePoint last{};
  int n = 0;
  for (std::int64_t f = 0; f < 2000; ++f) {
    const sched::TimePoint now = clock.frameStart(f) + Nanos(100'000);
    ASSERT_TRUE(edges.nextEdge(now, &edge)) << f;
    EXPECT_FALSE(edges.nextEdge(now, &edge));  // one edge a frame
    const double j = static_cast<double>((edge - clock.frameStart(f)).count());
    EXPECT_LE(std::abs(j), 3.0 * static_cast<double>(sd.count()));
    EXPECT_GT(edge, last);
    last = edge;
    sum += j;
    sum2 += j * j;
    ++n;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0, 300);
  EXPECT_NEAR(std::sqrt(var), 3000, 300);
  // Same seed, same edges, however they are polled.
  SimFrameEdges again(clock, sd, 42);
  EXPECT_EQ(again.edgeOf(77), edges.edgeOf(77));
  SimFrameEdges other(clock, sd, 43);
  EXPECT_NE(other.edgeOf(77), edges.edgeOf(77));
}

TEST(OfficeFrameEdges, DisabledProjectorSendsNothingThenResumes) {
  const ProjectorClock clock(spec(0, 0));
  SimFrameEdges edges(clock, Nanos(0), 1);
  sched::TimePoint edge{};
  ASSERT_TRUE(edges.nextEdge(clock.frameStart(2), &edge));
  EXPECT_EQ(edge, clock.frameStart(1));
  edges.setEnabled(false, clock.frameStart(2));
  EXPECT_FALSE(edges.nextEdge(clock.frameStart(10), &edge));
  edges.setEnabled(true, clock.frameStart(10) + Nanos(5));
  ASSERT_TRUE(edges.nextEdge(clock.frameStart(12), &edge));
  EXPECT_EQ(edge, clock.frameStart(11));  // the first frame after it came back
}

TEST(OfficeFrameEdges, FrameLockFollowsTheRateError) {
  const ProjectorClock clock(spec(120, 777));
  SimFrameEdges edges(clock, Nanos(2'000), 5);
  sched::FrameLock lock(sched::FrameLockConfig{});
  sched::TimePoint edge{};
  for (std::int64_t f = 0; f < 300; ++f) {
    const sched::TimePoint now = clock.frameStart(f) + Nanos(200'000);
    while (edges.nextEdge(now, &edge)) lock.addEdge(edge);
    lock.tick(now);
  }
  EXPECT_EQ(lock.state(), sched::LockState::Locked);
  // 120 ppm is 2 us a frame: the fit must see it, to well under a ppm.
  EXPECT_NEAR(lock.periodNs(), clock.truePeriodNs(), 16.67);  // 1 ppm
  // The lock numbers frames from its first edge: frame 0 of the clock (it starts after time 0).
  const sched::TimePoint predicted = lock.frameStart(400);
  EXPECT_NEAR(static_cast<double>((predicted - clock.frameStart(400)).count()), 0.0, 5'000.0);
}

}  // namespace
}  // namespace procam::hw::sim
