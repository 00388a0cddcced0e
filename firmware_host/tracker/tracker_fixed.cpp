#include "firmware_host/tracker/tracker_fixed.hpp"

#include <cmath>

#include "firmware_host/tracker/tracker_stereo.hpp"

namespace procam::unit {

std::expected<FixedTracker, std::string> FixedTracker::create(const cv::Vec3d& position_mm,
                                                              double ipd_mm, double yaw_rad) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(position_mm[i]))
      return std::unexpected("fixed viewer: position: expected three finite numbers (mm)");
  ViewerEyes eyes;
  if (ipd_mm == 0.0) {
    eyes.eye_mm[0] = position_mm;
    eyes.count = 1;
  } else {
    if (!(ipd_mm >= kMinIpdMm && ipd_mm <= kMaxIpdMm) || !std::isfinite(yaw_rad))
      return std::unexpected("fixed viewer: ipd " + std::to_string(ipd_mm) + " mm: expected " +
                             std::to_string(kMinIpdMm) + " to " + std::to_string(kMaxIpdMm) +
                             " mm and a finite yaw");
    eyes.eye_mm = eyesFromHead(position_mm, ipd_mm, yaw_rad);
    eyes.count = 2;
  }
  return FixedTracker(eyes);
}

std::expected<FixedTracker, std::string> FixedTracker::fromUnit(const hw::UnitDescription& unit,
                                                                double ipd_mm, double yaw_rad) {
  const auto& p = unit.viewer.position_m;
  auto t = create(cv::Vec3d(p[0], p[1], p[2]) * 1000.0, ipd_mm, yaw_rad);
  if (!t) return std::unexpected(unit.source_file + ": key 'viewer.position_m': " + t.error());
  return t;
}

std::expected<ViewerEyes, std::string> FixedTracker::eyeAt(sched::TimePoint display_time) {
  // The configured position holds at every time: it is "measured" whenever it is asked for.
  ViewerEyes e = eyes_;
  e.measured_at = display_time;
  return e;
}

}  // namespace procam::unit
