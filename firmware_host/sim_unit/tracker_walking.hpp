#pragma once
// The simulated office's walking viewer (hw/sim: the installation's viewer path) as a tracker
// with no latency and no noise: the ground truth a real tracker is compared against, and the
// viewer procamd follows in simulation. Stereo when given an IPD: the head faces along its
// direction of travel (held while it stands still).
#include <expected>
#include <string>

#include "firmware_host/tracker/tracker_source.hpp"
#include "hw/sim/office_world.hpp"

namespace procam::unit {

class WalkingViewerTracker final : public TrackerSource {
 public:
  // Borrows the world. Refuses an installation without a viewer path, or a bad IPD.
  static std::expected<WalkingViewerTracker, std::string> create(const hw::sim::OfficeWorld& world,
                                                                 double ipd_mm = 0.0);

  std::expected<ViewerEyes, std::string> eyeAt(sched::TimePoint display_time) override;
  TrackerStats stats() const override { return stats_; }
  std::string name() const override { return "walking viewer"; }

 private:
  WalkingViewerTracker(const hw::sim::OfficeWorld& world, double ipd_mm)
      : world_(&world), ipd_mm_(ipd_mm) {}
  const hw::sim::OfficeWorld* world_;
  double ipd_mm_;
  double yaw_rad_ = 0.0;  // last heading of travel
  TrackerStats stats_;
};

}  // namespace procam::unit
