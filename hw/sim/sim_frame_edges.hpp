#pragma once
// The projectors' own frame clock in the simulated office, and the frame-start edges it sends to
// the unit. A real projector runs from its own oscillator: its frames are a little longer or
// shorter than the unit's nominal period (a rate error in ppm) and start at an arbitrary phase,
// and the GPIO timestamps of its frame-start line carry some jitter. The executive's frame lock
// must follow these edges; the light transport uses the true clock to know which plane was shown
// when (so a trigger the lock places badly really does see the wrong slot).
#include <cstdint>
#include <vector>

#include "hw/sim/installation.hpp"
#include "sched/frame_grid.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::hw::sim {

// The overlap of an interval with one slot of one frame.
struct SlotOverlap {
  std::int64_t frame = 0;
  int slot = 0;
  sched::Nanos overlap{0};
};

class ProjectorClock {
 public:
  explicit ProjectorClock(const FrameClockSpec& spec);

  // Frame f starts at phase + round(f * P_true), with P_true the nominal integer period times
  // (1 + ppm 1e-6): exact for any f, so no error accumulates however long a run is.
  sched::TimePoint frameStart(std::int64_t frame) const;
  std::int64_t frameAt(sched::TimePoint t) const;
  // Slot k of frame f, cut as the unit's grid cuts a frame (I1), on the true frame length.
  sched::TimePoint slotStart(std::int64_t frame, int slot) const;
  // The grid of one frame, for code that takes a FrameGrid.
  sched::FrameGrid gridForFrame(std::int64_t frame) const;
  // Every (frame, slot) that [start, end) overlaps, in time order, with the overlap length.
  std::vector<SlotOverlap> overlaps(sched::TimePoint start, sched::TimePoint end) const;

  sched::Nanos nominalPeriod() const { return nominal_; }
  double truePeriodNs() const { return period_ns_; }
  int slotsPerFrame() const { return slots_; }

 private:
  sched::Nanos nominal_;
  double period_ns_;
  std::int64_t phase_ns_;
  int slots_;
};

// Frame-start edges as the GPIO input would timestamp them: the true frame start plus a Gaussian
// jitter (clamped to +-3 sigma and a quarter period so edges stay in order) drawn from the seed
// and the frame number, so the same seed gives the same edges whatever the polling pattern (I9).
class SimFrameEdges final : public sched::EdgeSource {
 public:
  // Edges of the frames that start after `start`.
  SimFrameEdges(const ProjectorClock& clock, sched::Nanos jitter_sd, std::uint64_t seed,
                sched::TimePoint start = sched::TimePoint{});

  bool nextEdge(sched::TimePoint now, sched::TimePoint* edge) override;

  // The timestamp the edge of `frame` carries (true start + jitter).
  sched::TimePoint edgeOf(std::int64_t frame) const;
  // A projector that disappears sends nothing: from `now`, edges are dropped until enabled again.
  void setEnabled(bool enabled, sched::TimePoint now);
  std::int64_t nextFrame() const { return next_; }

 private:
  const ProjectorClock& clock_;
  sched::Nanos jitter_sd_;
  std::uint64_t seed_;
  std::int64_t next_;
  bool enabled_ = true;
};

}  // namespace procam::hw::sim
