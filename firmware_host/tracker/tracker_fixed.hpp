#pragma once
// The untracked viewer: one position from the configuration (the unit description's
// viewer.position_m, metres, converted to the world frame's millimetres). Mono unless an
// interpupillary distance is given, then two eyes looking along `yaw_rad` (tracker_stereo.hpp).
#include <expected>
#include <string>

#include "firmware_host/tracker/tracker_source.hpp"
#include "hw/unit_description.hpp"

namespace procam::unit {

class FixedTracker final : public TrackerSource {
 public:
  // ipd_mm = 0: mono. Refuses a non-finite position or an IPD outside [kMinIpdMm, kMaxIpdMm].
  static std::expected<FixedTracker, std::string> create(const cv::Vec3d& position_mm,
                                                         double ipd_mm = 0.0, double yaw_rad = 0.0);
  // From the unit description: viewer.position_m in metres.
  static std::expected<FixedTracker, std::string> fromUnit(const hw::UnitDescription& unit,
                                                           double ipd_mm = 0.0,
                                                           double yaw_rad = 0.0);

  std::expected<ViewerEyes, std::string> eyeAt(sched::TimePoint display_time) override;
  TrackerStats stats() const override { return stats_; }
  std::string name() const override { return "fixed"; }

 private:
  explicit FixedTracker(ViewerEyes eyes) : eyes_(eyes) { stats_.samples = 1; }
  ViewerEyes eyes_;
  TrackerStats stats_;
};

}  // namespace procam::unit
