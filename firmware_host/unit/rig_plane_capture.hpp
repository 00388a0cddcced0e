#pragma once
// PlaneCapture through a whole unit (plan_runner.hpp: the simulated unit, or the hardware unit on
// its real drivers): each plane is shown for one whole frame by the projector (every slot carries
// it, the other projectors dark), every camera is triggered in the frame's first slot by the
// executive over GPIO, its frame comes back over V4L2 and is matched to its trigger. Each call runs
// a calibration-style plan: `lead_in` dark frames for the frame lock to lock, then one frame per
// plane; planes whose capture came back invalid (a lost frame, a late trigger) are shown again in a
// further run, up to `attempts` runs. Same result as SimLightPlaneCapture, so calibration code runs
// on either.
#include <functional>

#include "firmware_host/unit/plan_runner.hpp"
#include "firmware_host/unit/plane_capture.hpp"
#include "firmware_host/unit/unit_types.hpp"

namespace procam::unit {

struct RigCaptureOptions {
  int lead_in = 20;  // dark frames before the first plane (the lock locks after ~10)
  int attempts = 3;  // runs before a plane without a valid capture is an error
  // Asked every frame (RunHooks::stop): true ends the capture after the current frame, and
  // capturePlanes returns "stopped after K of N planes ..." (a signal's clean stop).
  std::function<bool()> stop;
};

class RigPlaneCapture final : public PlaneCapture {
 public:
  explicit RigPlaneCapture(PlanRunner& unit, RigCaptureOptions options = {});

  std::expected<std::vector<std::vector<cv::Mat>>, std::string> capturePlanes(
      int projector, std::span<const cv::Mat> planes) override;
  int cameraCount() const override;

  // The plan one run shows: lead-in, then plane `planes[i]`'s index in frame lead_in + i.
  static sched::SlotPlan planFor(const sched::SlotPlan& unit_plan, const sched::UnitTiming& timing,
                                 int projector, const std::vector<int>& planes, int lead_in);
  int runs() const { return runs_; }

 private:
  PlanRunner& unit_;
  RigCaptureOptions opt_;
  int runs_ = 0;
};

}  // namespace procam::unit
