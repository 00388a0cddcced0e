#include "firmware_host/unit/rig_plane_capture.hpp"

#include <algorithm>

namespace procam::unit {

RigPlaneCapture::RigPlaneCapture(PlanRunner& unit, RigCaptureOptions options)
    : unit_(unit), opt_(options) {}

int RigPlaneCapture::cameraCount() const {
  return static_cast<int>(unit_.unit().cameras.size());
}

sched::SlotPlan RigPlaneCapture::planFor(const sched::SlotPlan& u, const sched::UnitTiming& timing,
                                         int projector, const std::vector<int>& planes,
                                         int lead_in) {
  sched::SlotPlan plan;
  plan.kind = sched::PlanKind::Calibration;
  plan.slots_per_frame = u.slots_per_frame;
  plan.projectors = u.projectors;
  plan.cameras = u.cameras;
  const auto slots = static_cast<std::size_t>(u.slots_per_frame);
  sched::FramePlan dark;
  dark.projectors.assign(static_cast<std::size_t>(u.projectors), std::vector<sched::Slot>(slots));
  for (int i = 0; i < lead_in; ++i) plan.frames.push_back(dark);
  constexpr std::uint8_t kAll = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;
  for (int index : planes) {
    sched::FramePlan f = dark;
    // The plane is a "pattern" of the calibration set: its index is the caller's plane number.
    f.projectors[static_cast<std::size_t>(projector)].assign(
        slots, sched::Slot{sched::SlotRole::Pattern, kAll, static_cast<std::int16_t>(index)});
    for (int c = 0; c < u.cameras; ++c) {
      const auto& cam = timing.cameras[static_cast<std::size_t>(c)];
      // As the plan builder places a capture: after the mirrors settle, less the fastest path.
      const sched::Nanos offset =
          std::max(sched::Nanos(0), timing.settle - cam.trigger_latency_min);
      f.triggers.push_back(sched::CaptureTrigger{0, c, projector, offset, cam.exposure});
    }
    plan.frames.push_back(std::move(f));
  }
  return plan;
}

std::expected<std::vector<std::vector<cv::Mat>>, std::string> RigPlaneCapture::capturePlanes(
    int projector, std::span<const cv::Mat> planes) {
  const auto& desc = unit_.unit();
  if (projector < 0 || static_cast<std::size_t>(projector) >= desc.projectors.size())
    return std::unexpected("capturePlanes: projector " + std::to_string(projector) +
                           ": expected 0 to " + std::to_string(desc.projectors.size() - 1));
  const auto& pd = desc.projectors[static_cast<std::size_t>(projector)];
  if (!unit_.capturesImages())
    return std::unexpected(
        "capturePlanes: the unit runs with captures off (no pixels in its captures): expected "
        "SimUnitOptions::captures or HardwareUnitOptions::keep_images on");
  const cv::Size size(pd.width, pd.height);
  if (planes.size() > 32767)
    return std::unexpected("capturePlanes: " + std::to_string(planes.size()) +
                           " planes: expected at most 32767");
  // Each plane as a packed frame: every slot lit where the plane is.
  std::vector<cv::Mat> packed;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const cv::Mat& p = planes[i];
    if (p.size() != size || p.type() != CV_8UC1)
      return std::unexpected("capturePlanes: plane " + std::to_string(i) + " for projector " +
                             pd.name + ": " + std::to_string(p.cols) + "x" +
                             std::to_string(p.rows) + " type " + std::to_string(p.type()) +
                             ": expected CV_8UC1 " + std::to_string(size.width) + "x" +
                             std::to_string(size.height));
    const std::int32_t all = static_cast<std::int32_t>((1u << desc.timing.slots_per_frame) - 1u);
    cv::Mat m(size, CV_32SC1, cv::Scalar(0));
    m.setTo(cv::Scalar(all), p != 0);
    packed.push_back(std::move(m));
  }
  std::vector<cv::Mat> dark;
  for (const auto& q : desc.projectors)
    dark.push_back(cv::Mat::zeros(cv::Size(q.width, q.height), CV_32SC1));

  const std::size_t cams = desc.cameras.size();
  std::vector<std::vector<cv::Mat>> out(planes.size(), std::vector<cv::Mat>(cams));
  std::vector<int> todo(planes.size());
  for (std::size_t i = 0; i < planes.size(); ++i) todo[i] = static_cast<int>(i);
  for (int attempt = 0; attempt < opt_.attempts && !todo.empty(); ++attempt) {
    const sched::SlotPlan plan = planFor(unit_.plan(), desc.timing, projector, todo, opt_.lead_in);
    RunHooks hooks;
    hooks.frame_source = [&](const FrameRequest& r) -> cv::Mat {
      const auto& s = (*r.slots)[0];
      if (r.projector == projector && s.role == sched::SlotRole::Pattern && s.index >= 0)
        return packed[static_cast<std::size_t>(s.index)];
      return dark[static_cast<std::size_t>(r.projector)];
    };
    hooks.on_capture = [&](const MatchedCapture& c) {
      if (!c.valid || c.projector != projector || c.role != sched::SlotRole::Pattern ||
          c.pattern < 0 || static_cast<std::size_t>(c.pattern) >= planes.size())
        return;
      out[static_cast<std::size_t>(c.pattern)][static_cast<std::size_t>(c.camera)] = c.image;
    };
    hooks.stop = opt_.stop;
    ++runs_;
    if (auto r = unit_.runPlan(plan, static_cast<std::int64_t>(plan.frames.size()) + 1, hooks); !r)
      return std::unexpected("capturePlanes: " + r.error());
    std::vector<int> still;
    for (int i : todo) {
      const auto& row = out[static_cast<std::size_t>(i)];
      if (std::any_of(row.begin(), row.end(), [](const cv::Mat& m) { return m.empty(); }))
        still.push_back(i);
    }
    todo = std::move(still);
    if (opt_.stop && opt_.stop())
      return std::unexpected("stopped after " + std::to_string(planes.size() - todo.size()) +
                             " of " + std::to_string(planes.size()) + " planes of projector " +
                             pd.name);
  }
  if (!todo.empty())
    return std::unexpected("capturePlanes: projector " + pd.name + ": plane " +
                           std::to_string(todo.front()) + " (and " +
                           std::to_string(todo.size() - 1) + " more) got no valid capture from " +
                           "every camera in " + std::to_string(opt_.attempts) + " runs");
  return out;
}

}  // namespace procam::unit
