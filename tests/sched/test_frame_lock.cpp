// Frame lock: the executive's grid follows the projector's frame-start edges (rate and phase
// errors, steps, missing, extra and jittered edges, holdover and relock).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sched/executive.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/wake_latency.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::sched {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

// A projector's frame-start line: edges at phase + n * period (period = nominal * (1 + ppm)),
// with optional jitter, gaps, spurious edges and a step at a given frame.
class ProjectorEdges final : public EdgeSource {
 public:
  double ppm = 0;
  Nanos phase{0};
  Nanos jitter_max{0};
  std::int64_t drop_from = -1, drop_to = -1;  // frames without an edge
  std::int64_t glitch_every = 0;              // a spurious edge mid-frame every N frames
  std::int64_t step_at = -1;
  Nanos step_phase{0};
  double step_ppm = 0;

  double periodNs(std::int64_t n) const {
    const double p = 16'666'667.0 * (1 + (step_at >= 0 && n >= step_at ? step_ppm : ppm) * 1e-6);
    return p;
  }
  // True time of frame n's edge.
  TimePoint edgeTime(std::int64_t n) const {
    double t;
    if (step_at >= 0 && n >= step_at) {
      t = static_cast<double>(phase.count()) + step_at * periodNs(0) +
          static_cast<double>(step_phase.count()) + (n - step_at) * periodNs(n);
    } else {
      t = static_cast<double>(phase.count()) + n * periodNs(n);
    }
    return atNanos(static_cast<std::int64_t>(std::llround(t)));
  }

  bool nextEdge(TimePoint now, TimePoint* edge) override {
    for (;;) {
      if (pending_glitch_ && glitch_at_ <= now) {
        pending_glitch_ = false;
        *edge = glitch_at_;
        return true;
      }
      const TimePoint t = edgeTime(n_) + jitterFor(n_);
      if (t > now) return false;
      const std::int64_t n = n_++;
      if (glitch_every > 0 && n % glitch_every == 3) {
        pending_glitch_ = true;
        glitch_at_ = t + Nanos(7'000'000);
      }
      if (n >= drop_from && n < drop_to) continue;
      *edge = t;
      return true;
    }
  }

 private:
  Nanos jitterFor(std::int64_t n) const {
    if (jitter_max.count() == 0) return Nanos(0);
    SplitMix64 r(static_cast<std::uint64_t>(n) * 7919 + 1);
    return Nanos(static_cast<std::int64_t>((r.uniform() * 2 - 1) * jitter_max.count()));
  }
  std::int64_t n_ = 0;
  bool pending_glitch_ = false;
  TimePoint glitch_at_{};
};

// Runs the executive and records, per frame, the phase error between the grid's frame start and
// the projector's true edge nearest to it.
struct LockRun {
  std::vector<double> phase_error_us;
  std::vector<LockState> state;
};

LockRun runLocked(ProjectorEdges& edges, std::int64_t frames) {
  SimulatedClock clock;
  ExecutiveConfig cfg;
  cfg.unit = test::testUnit();
  cfg.plan = buildPlan(test::request(PlanKind::DisplayOnly), cfg.unit).value();
  cfg.lock.nominal_period = framePeriodForRate(60);
  Executive exec(clock, cfg, nullptr, &edges);
  LockRun out;
  // The real-time "present" task runs once a frame after the lock update: sample there.
  exec.bind("present", [&](const TaskContext& ctx) {
    const TimePoint ours = exec.grid().frameStart(ctx.frame);
    double best = 1e18;
    const auto guess = static_cast<std::int64_t>(std::llround(
        static_cast<double>((ours.time_since_epoch() - edges.phase).count()) / edges.periodNs(0)));
    for (std::int64_t n = guess - 2; n <= guess + 2; ++n) {
      const double d = static_cast<double>((ours - edges.edgeTime(n)).count()) / 1000.0;
      if (std::abs(d) < std::abs(best)) best = d;
    }
    out.phase_error_us.push_back(best);
    out.state.push_back(LockState::Unlocked);
  });
  exec.run(frames);
  return out;
}

double worstAfter(const LockRun& r, std::size_t from, std::size_t to = SIZE_MAX) {
  double w = 0;
  for (std::size_t i = from; i < std::min(to, r.phase_error_us.size()); ++i)
    w = std::max(w, std::abs(r.phase_error_us[i]));
  return w;
}

TEST(FrameLock, LocksWithinSixtyFramesFromOneMillisecondAndTwoHundredPpm) {
  for (double ppm : {200.0, -200.0}) {
    ProjectorEdges edges;
    edges.ppm = ppm;
    edges.phase = milliseconds(1);
    const auto r = runLocked(edges, 600);
    EXPECT_GT(std::abs(r.phase_error_us[0]), 900);  // it starts 1 ms off
    EXPECT_LT(worstAfter(r, 60), 20.0) << "ppm " << ppm;
    EXPECT_LT(worstAfter(r, 100), 1.0) << "ppm " << ppm;  // noise-free edges: sub-us
  }
}

TEST(FrameLock, FollowsJitteredEdgesWithinTwentyMicroseconds) {
  ProjectorEdges edges;
  edges.ppm = 150;
  edges.phase = microseconds(-700);
  edges.jitter_max = microseconds(15);
  const auto r = runLocked(edges, 1200);
  EXPECT_LT(worstAfter(r, 60), 20.0);
}

TEST(FrameLock, HoldsOverWhenEdgesStopAndRelocksWhenTheyReturn) {
  ProjectorEdges edges;
  edges.ppm = 100;
  edges.phase = microseconds(300);
  edges.drop_from = 200;
  edges.drop_to = 500;  // 5 s without edges
  const auto r = runLocked(edges, 800);
  // Holdover with the estimated period keeps the grid on the projector.
  EXPECT_LT(worstAfter(r, 60, 500), 20.0);
  EXPECT_LT(worstAfter(r, 560), 20.0);
}

TEST(FrameLock, IgnoresSpuriousEdges) {
  ProjectorEdges edges;
  edges.ppm = -50;
  edges.glitch_every = 10;
  const auto r = runLocked(edges, 600);
  EXPECT_LT(worstAfter(r, 60), 20.0);
}

TEST(FrameLock, FollowsPhaseAndRateSteps) {
  ProjectorEdges edges;
  edges.ppm = 0;
  edges.step_at = 300;
  edges.step_phase = milliseconds(2);  // e.g. the source restarted its frame
  edges.step_ppm = 180;
  const auto r = runLocked(edges, 900);
  EXPECT_LT(worstAfter(r, 60, 300), 20.0);
  EXPECT_GT(worstAfter(r, 300, 302), 1000.0);  // the step is seen
  EXPECT_LT(worstAfter(r, 360), 20.0);         // and followed within 60 frames
}

TEST(FrameLock, UnitLevelStates) {
  FrameLock lock;
  EXPECT_EQ(lock.state(), LockState::Unlocked);
  TimePoint t = atNanos(1'000'000);
  for (int i = 0; i < 20; ++i) {
    lock.addEdge(t);
    t += Nanos(16'666'667);
  }
  EXPECT_EQ(lock.state(), LockState::Locked);
  EXPECT_NEAR(lock.periodNs(), 16'666'667, 1e-3);
  EXPECT_FALSE(lock.addEdge(t - Nanos(8'000'000)));  // mid-frame: spurious
  lock.tick(t + milliseconds(100));
  EXPECT_EQ(lock.state(), LockState::Holdover);
}

}  // namespace
}  // namespace procam::sched
