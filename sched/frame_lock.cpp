#include "sched/frame_lock.hpp"

#include <algorithm>
#include <cmath>

namespace procam::sched {

const char* lockStateName(LockState s) {
  switch (s) {
    case LockState::Unlocked:
      return "unlocked";
    case LockState::Acquiring:
      return "acquiring";
    case LockState::Locked:
      return "locked";
    case LockState::Holdover:
      return "holdover";
    case LockState::FreeRunning:
      return "free-running";
  }
  return "?";
}

FrameLock::FrameLock(FrameLockConfig config)
    : cfg_(config), period_ns_(static_cast<double>(config.nominal_period.count())) {}

void FrameLock::reset(TimePoint edge) {
  base_ = edge;
  count_ = 0;
  head_ = 0;
  last_n_ = 0;
  n_[0] = 0;
  t_[0] = 0;
  count_ = 1;
  head_ = 1;
  epoch_ns_ = 0;
  period_ns_ = static_cast<double>(cfg_.nominal_period.count());
  last_edge_ = edge;
  good_run_ = 0;
  bad_run_ = 0;
  state_ = LockState::Acquiring;
}

TimePoint FrameLock::frameStart(std::int64_t n) const {
  const double t = epoch_ns_ + static_cast<double>(n) * period_ns_;
  return base_ + Nanos(static_cast<std::int64_t>(std::llround(t)));
}

std::int64_t FrameLock::frameOf(TimePoint t) const {
  const double d = static_cast<double>((t - base_).count()) - epoch_ns_;
  return static_cast<std::int64_t>(std::llround(d / period_ns_));
}

bool FrameLock::addEdge(TimePoint edge) {
  if (count_ == 0) {
    reset(edge);
    return true;
  }
  const std::int64_t n = frameOf(edge);
  const Nanos residual = edge - frameStart(n);
  const bool far = std::abs(residual.count()) > cfg_.reject_beyond.count();
  if (n <= last_n_ || far) {
    ++rejected_;
    if (++bad_run_ >= cfg_.relock_after || (far && state_ == LockState::Acquiring && count_ < 2)) {
      ++relocks_;
      reset(edge);
      return true;
    }
    return false;
  }
  bad_run_ = 0;
  last_phase_error_ = residual;
  n_[static_cast<std::size_t>(head_)] = n;
  t_[static_cast<std::size_t>(head_)] = (edge - base_).count();
  head_ = (head_ + 1) % kWindow;
  count_ = std::min(count_ + 1, kWindow);
  last_n_ = n;
  last_edge_ = edge;
  refit();
  good_run_ = std::abs(residual.count()) < cfg_.locked_phase_error.count() ? good_run_ + 1 : 0;
  state_ = good_run_ >= cfg_.lock_after ? LockState::Locked : LockState::Acquiring;
  return true;
}

void FrameLock::refit() {
  // Least squares t = a + b n over the window, in coordinates relative to the oldest sample so
  // that the sums stay far inside double precision however long the unit runs.
  const int oldest = count_ < kWindow ? 0 : head_;
  const auto n0 = n_[static_cast<std::size_t>(oldest)];
  const auto t0 = t_[static_cast<std::size_t>(oldest)];
  double sn = 0, st = 0, snn = 0, snt = 0;
  for (int i = 0; i < count_; ++i) {
    const double dn = static_cast<double>(n_[static_cast<std::size_t>(i)] - n0);
    const double dt = static_cast<double>(t_[static_cast<std::size_t>(i)] - t0);
    sn += dn;
    st += dt;
    snn += dn * dn;
    snt += dn * dt;
  }
  const double k = count_;
  const double denom = k * snn - sn * sn;
  double b = period_ns_;
  if (denom > 0) b = (k * snt - sn * st) / denom;
  const double nominal = static_cast<double>(cfg_.nominal_period.count());
  const double limit = nominal * cfg_.max_rate_error_ppm * 1e-6;
  b = std::clamp(b, nominal - limit, nominal + limit);
  const double a = (st - b * sn) / k;  // time of frame n0, relative to t0
  period_ns_ = b;
  epoch_ns_ = static_cast<double>(t0) + a - static_cast<double>(n0) * b;
}

void FrameLock::tick(TimePoint now) {
  if (state_ == LockState::Unlocked || state_ == LockState::Holdover) return;
  const auto silent = static_cast<double>((now - last_edge_).count());
  if (silent > cfg_.holdover_after_frames * period_ns_) {
    state_ = LockState::Holdover;
    good_run_ = 0;
  }
}

}  // namespace procam::sched
