#include "firmware_host/sim_unit/sim_calibration.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

namespace procam::unit {

BoardSession simBoardSession(hw::sim::OfficeWorld& world, const SimChessboard& board,
                             const std::vector<ProjectorBoardPoses>& poses) {
  return simBoardSession(world, board, poses, planIntrinsicsPoses(world, board));
}

BoardSession simBoardSession(hw::sim::OfficeWorld& world, const SimChessboard& board,
                             const std::vector<ProjectorBoardPoses>& poses_in,
                             const std::vector<IntrinsicsBoardPose>& lens_in) {
  // Shared by both callbacks, so a copied session stays valid.
  auto poses = std::make_shared<const std::vector<ProjectorBoardPoses>>(poses_in);
  auto lens = std::make_shared<const std::vector<IntrinsicsBoardPose>>(lens_in);
  BoardSession s;
  s.board = board.board;
  for (const auto& p : *poses) {
    s.views.push_back(static_cast<int>(p.board_to_world.size()));
    s.no_views.push_back(p.reason);
  }
  s.place = [&world, poses, name = board.object](int projector,
                                                 int view) -> std::expected<void, std::string> {
    if (projector < 0 || projector >= static_cast<int>(poses->size()) || view < 0 ||
        view >=
            static_cast<int>((*poses)[static_cast<std::size_t>(projector)].board_to_world.size()))
      return std::unexpected("board pose " + std::to_string(view) + " of projector " +
                             std::to_string(projector) + " was not planned");
    return world.moveObject(name, (*poses)[static_cast<std::size_t>(projector)]
                                      .board_to_world[static_cast<std::size_t>(view)]);
  };
  for (const auto& l : *lens) s.intrinsics_views.push_back(l.projector);
  s.place_intrinsics = [&world, lens,
                        name = board.object](int view) -> std::expected<void, std::string> {
    if (view < 0 || view >= static_cast<int>(lens->size()))
      return std::unexpected("lens board pose " + std::to_string(view) + " was not planned");
    return world.moveObject(name, (*lens)[static_cast<std::size_t>(view)].board_to_world);
  };
  return s;
}

vision::Pose surveyedCamera0(const hw::sim::OfficeWorld& world) {
  return world.camera(0).world_to_device;
}

namespace {

DeviceError compare(const DeviceCalibration& est, const DeviceReport& rep,
                    const hw::sim::DeviceSpec& truth, bool projector) {
  DeviceError e;
  e.name = est.name;
  e.projector = projector;
  e.calibrated = est.calibrated;
  e.detail = rep.detail;
  if (!est.calibrated) return e;
  e.fx_pct = 100.0 * (est.model.fx() - truth.model.fx()) / truth.model.fx();
  e.fy_pct = 100.0 * (est.model.fy() - truth.model.fy()) / truth.model.fy();
  e.principal_px = std::hypot(est.model.cx() - truth.model.cx(), est.model.cy() - truth.model.cy());
  e.position_mm =
      cv::norm(est.world_to_device.centreOfTarget() - truth.world_to_device.centreOfTarget());
  e.rotation_deg = vision::rotationDifferenceDeg(est.world_to_device.R, truth.world_to_device.R);
  e.rms_px = est.rms_px;
  return e;
}

}  // namespace

std::expected<CalibrationErrorReport, std::string> compareWithTruth(
    const UnitCalibrationResult& result, const hw::sim::OfficeWorld& world) {
  CalibrationErrorReport r;
  const auto& cal = result.calibration;
  for (std::size_t c = 0; c < cal.cameras.size(); ++c) {
    const int i = world.cameraIndex(cal.cameras[c].name);
    if (i < 0)
      return std::unexpected("calibration report: camera '" + cal.cameras[c].name +
                             "' is not in the simulated office");
    r.devices.push_back(compare(cal.cameras[c], result.cameras[c], world.camera(i), false));
  }
  for (std::size_t p = 0; p < cal.projectors.size(); ++p) {
    const int i = world.projectorIndex(cal.projectors[p].name);
    if (i < 0)
      return std::unexpected("calibration report: projector '" + cal.projectors[p].name +
                             "' is not in the simulated office");
    r.devices.push_back(compare(cal.projectors[p], result.projectors[p], world.projector(i), true));
  }
  return r;
}

std::string CalibrationErrorReport::markdown() const {
  std::string s =
      "| device | kind | calibrated | fx err % | fy err % | principal point err px | position err "
      "mm | rotation err deg | RMS px | how |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  char nums[256];
  for (const auto& d : devices) {
    s += "| " + d.name + " | " + (d.projector ? "projector" : "camera") + " | ";
    if (d.calibrated) {
      std::snprintf(nums, sizeof nums, "yes | %+.3f | %+.3f | %.2f | %.2f | %.3f | %.3f | ",
                    d.fx_pct, d.fy_pct, d.principal_px, d.position_mm, d.rotation_deg, d.rms_px);
      s += nums;
    } else {
      s += "no | | | | | | | ";
    }
    s += d.detail + " |\n";
  }
  return s;
}

}  // namespace procam::unit
