#include "hw/sim/sim_frame_edges.hpp"

#include <algorithm>
#include <cmath>

#include "sched/wake_latency.hpp"

namespace procam::hw::sim {

ProjectorClock::ProjectorClock(const FrameClockSpec& spec)
    : nominal_(sched::framePeriodForRate(spec.rate_hz)),
      period_ns_(static_cast<double>(nominal_.count()) * (1.0 + spec.rate_error_ppm * 1e-6)),
      phase_ns_(std::llround(spec.phase_us * 1000.0)),
      slots_(spec.slots_per_frame) {}

sched::TimePoint ProjectorClock::frameStart(std::int64_t frame) const {
  // long double keeps f * P exact to well under a nanosecond for centuries of frames.
  const long double t = static_cast<long double>(frame) * static_cast<long double>(period_ns_);
  return sched::atNanos(phase_ns_ + std::llround(t));
}

std::int64_t ProjectorClock::frameAt(sched::TimePoint t) const {
  const long double rel = static_cast<long double>(sched::toNanos(t) - phase_ns_);
  auto f = static_cast<std::int64_t>(std::floor(rel / static_cast<long double>(period_ns_)));
  // Rounding in frameStart can put the boundary a nanosecond either side of rel / P.
  while (frameStart(f) > t) --f;
  while (frameStart(f + 1) <= t) ++f;
  return f;
}

sched::TimePoint ProjectorClock::slotStart(std::int64_t frame, int slot) const {
  const sched::TimePoint s = frameStart(frame);
  const std::int64_t len = (frameStart(frame + 1) - s).count();
  return s + sched::Nanos(slot * len / slots_);
}

sched::FrameGrid ProjectorClock::gridForFrame(std::int64_t frame) const {
  sched::FrameGrid g(frameStart(frame), frameStart(frame + 1) - frameStart(frame), slots_);
  g.reanchor(frame, frameStart(frame), frameStart(frame + 1) - frameStart(frame));
  return g;
}

std::vector<SlotOverlap> ProjectorClock::overlaps(sched::TimePoint start,
                                                  sched::TimePoint end) const {
  std::vector<SlotOverlap> out;
  if (!(end > start)) return out;
  for (std::int64_t f = frameAt(start); frameStart(f) < end; ++f)
    for (int k = 0; k < slots_; ++k) {
      const sched::TimePoint a = std::max(start, slotStart(f, k));
      const sched::TimePoint b =
          std::min(end, k + 1 < slots_ ? slotStart(f, k + 1) : frameStart(f + 1));
      if (b > a) out.push_back({f, k, b - a});
    }
  return out;
}

SimFrameEdges::SimFrameEdges(const ProjectorClock& clock, sched::Nanos jitter_sd,
                             std::uint64_t seed, sched::TimePoint start)
    : clock_(clock), jitter_sd_(jitter_sd), seed_(seed), next_(clock.frameAt(start) + 1) {}

sched::TimePoint SimFrameEdges::edgeOf(std::int64_t frame) const {
  const sched::TimePoint t = clock_.frameStart(frame);
  if (jitter_sd_.count() == 0) return t;
  // One generator per frame, seeded from (seed, frame): edges do not depend on who asked when.
  sched::SplitMix64 rng(seed_ ^ (static_cast<std::uint64_t>(frame) * 0x9E3779B97F4A7C15ull));
  const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
  const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  const double limit = std::min(3.0 * static_cast<double>(jitter_sd_.count()),
                                0.25 * static_cast<double>(clock_.nominalPeriod().count()));
  const double j = std::clamp(g * static_cast<double>(jitter_sd_.count()), -limit, limit);
  return t + sched::Nanos(std::llround(j));
}

bool SimFrameEdges::nextEdge(sched::TimePoint now, sched::TimePoint* edge) {
  if (!enabled_) return false;
  const sched::TimePoint e = edgeOf(next_);
  if (e > now) return false;
  *edge = e;
  ++next_;
  return true;
}

void SimFrameEdges::setEnabled(bool enabled, sched::TimePoint now) {
  if (enabled && !enabled_) next_ = clock_.frameAt(now) + 1;
  enabled_ = enabled;
}

}  // namespace procam::hw::sim
