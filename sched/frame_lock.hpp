#pragma once
// Follows the projector's frame-start edges: estimates the frame epoch and period from their
// timestamps so that the slot grid (and so every trigger) stays on the projector's frames.
//
// Method: each edge is numbered by the frame it is nearest to on the current estimate; a least-
// squares line t = epoch + n * period through the last `window` edges gives both unknowns (a
// first-order fit, like an NTP/PTP servo with infinite loop gain on a sliding window). Edges too
// far from the prediction are treated as spurious while locked; a run of them (the projector
// restarted) drops the lock and acquires again. With no edges, the last estimate holds over.
#include <array>
#include <cstdint>

#include "sched/time.hpp"

namespace procam::sched {

// FreeRunning is never a FrameLock's own state: it is an executive's with no frame-start edges to
// lock to (ExecutiveStats::lock_state), kept in the same type so that one name set serves both.
enum class LockState : std::uint8_t { Unlocked, Acquiring, Locked, Holdover, FreeRunning };
const char* lockStateName(LockState s);

struct FrameLockConfig {
  Nanos nominal_period{16'666'667};
  double max_rate_error_ppm = 500;   // estimates outside nominal +/- this are refused
  Nanos locked_phase_error{20'000};  // |phase error| under this for `lock_after` edges: locked
  int lock_after = 8;
  Nanos reject_beyond{1'000'000};  // while locked, an edge this far from prediction is spurious
  int relock_after = 4;            // consecutive spurious edges that mean "the projector moved"
  int holdover_after_frames = 3;   // no edge for this many frames: holdover
};

class FrameLock {
 public:
  static constexpr int kWindow = 32;
  explicit FrameLock(FrameLockConfig config = {});

  // Feeds one edge. Returns false when it was rejected as spurious.
  bool addEdge(TimePoint edge);
  // Called once a frame so that a missing edge is noticed (holdover).
  void tick(TimePoint now);

  LockState state() const { return state_; }
  bool hasEstimate() const { return count_ >= 2; }
  // The estimated start of the frame numbered n (frame numbering is the lock's own: the first
  // edge is frame 0), and the estimated period.
  TimePoint frameStart(std::int64_t n) const;
  Nanos period() const { return Nanos(static_cast<std::int64_t>(period_ns_ + 0.5)); }
  double periodNs() const { return period_ns_; }
  std::int64_t frameOf(TimePoint t) const;
  // Last edge minus its predicted time before it was added (signed).
  Nanos lastPhaseError() const { return last_phase_error_; }
  std::uint64_t rejectedEdges() const { return rejected_; }
  std::uint64_t relocks() const { return relocks_; }

 private:
  void reset(TimePoint edge);
  void refit();

  FrameLockConfig cfg_;
  LockState state_ = LockState::Unlocked;
  // Ring of (frame number, edge time relative to base_) for the fit.
  std::array<std::int64_t, kWindow> n_{};
  std::array<std::int64_t, kWindow> t_{};
  int count_ = 0, head_ = 0;
  TimePoint base_{};     // the first edge since the last reset: keeps sums small
  double epoch_ns_ = 0;  // fitted time of frame 0, relative to base_
  double period_ns_ = 0;
  TimePoint last_edge_{};
  std::int64_t last_n_ = 0;
  int good_run_ = 0, bad_run_ = 0;
  Nanos last_phase_error_{0};
  std::uint64_t rejected_ = 0, relocks_ = 0;
};

}  // namespace procam::sched
