#include "firmware_host/sim_unit/tracker_walking.hpp"

#include <cmath>

#include "firmware_host/tracker/tracker_stereo.hpp"

namespace procam::unit {

std::expected<WalkingViewerTracker, std::string> WalkingViewerTracker::create(
    const hw::sim::OfficeWorld& world, double ipd_mm) {
  if (!world.viewerEye(sched::atNanos(0)))
    return std::unexpected("walking viewer: the installation has no viewer path (key 'viewer')");
  if (ipd_mm != 0.0 && !(ipd_mm >= kMinIpdMm && ipd_mm <= kMaxIpdMm))
    return std::unexpected("walking viewer: ipd " + std::to_string(ipd_mm) + " mm: expected 0 " +
                           "(mono) or " + std::to_string(kMinIpdMm) + " to " +
                           std::to_string(kMaxIpdMm) + " mm");
  return WalkingViewerTracker(world, ipd_mm);
}

std::expected<ViewerEyes, std::string> WalkingViewerTracker::eyeAt(sched::TimePoint t) {
  const auto here = world_->viewerEye(t);
  if (!here) return std::unexpected("walking viewer: no viewer path");
  ViewerEyes e;
  e.measured_at = t;
  ++stats_.samples;
  if (ipd_mm_ == 0.0) {
    e.eye_mm[0] = *here;
    return e;
  }
  // Heading from the motion over +-20 ms (a central difference); below 1 mm/s the viewer is
  // standing and keeps the last heading, so waypoints that pause do not spin the head.
  constexpr std::int64_t kHalfNs = 20'000'000;
  const auto before = world_->viewerEye(t - sched::Nanos(kHalfNs));
  const auto after = world_->viewerEye(t + sched::Nanos(kHalfNs));
  if (before && after) {
    const cv::Vec3d d = *after - *before;
    const double planar = std::hypot(d[0], d[1]);
    if (planar > 1.0 * 2 * kHalfNs * 1e-9) yaw_rad_ = std::atan2(d[1], d[0]);
  }
  e.eye_mm = eyesFromHead(*here, ipd_mm_, yaw_rad_);
  e.count = 2;
  return e;
}

}  // namespace procam::unit
