// The calibrate stage: the technician holds the chessboard at the planned poses, the unit shows
// its codes through the executive and the drivers (RigPlaneCapture) and calibrates every device
// it can; the result is compared with the simulation's true devices.
#include <cstdio>

#include "firmware_host/host/job_stages.hpp"
#include "firmware_host/unit/calibration_board_poses.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "firmware_host/unit/sim_calibration.hpp"
#include "firmware_host/unit/unit_calibration_io.hpp"

namespace procam::host {

std::expected<void, std::string> runCalibrateStage(JobContext& c) {
  auto& world = c.unit->world();
  const double t0 = c.wallSeconds();
  unit::RigPlaneCapture capture(*c.unit);
  c.progress.update("calibrate", "planning board poses");
  const auto poses = unit::planBoardPoses(world, c.board);
  const unit::BoardSession session = unit::simBoardSession(world, c.board, poses);
  unit::UnitCalibrationOptions opt;
  opt.camera0_world_to_device = unit::surveyedCamera0(world);
  opt.progress = [&](const std::string& line) { c.progress.update("calibrate", line); };
  auto result = unit::calibrateUnit(capture, c.unit_desc, session, opt);
  if (!result) return std::unexpected("calibrate: " + result.error());
  // The technician takes the board away again.
  if (auto r = world.moveObject(c.board.object, unit::parkedBoardPose(c.installation)); !r)
    return std::unexpected("calibrate: " + r.error());
  auto errors = unit::compareWithTruth(*result, world);
  if (!errors) return std::unexpected("calibrate: " + errors.error());
  auto written = c.out.writeWith("calibration.yml", [&](const std::filesystem::path& tmp) {
    return unit::writeUnitCalibration(tmp, result->calibration, c.unit_desc.name);
  });
  if (!written) return std::unexpected(written.error());
  c.calibration = result->calibration;

  char head[256];
  std::snprintf(head, sizeof head,
                "%d planes shown through the executive, the simulated GPIO and V4L2 (%d capture "
                "runs), %.1f s wall. Written: calibration.yml (OpenCV FileStorage).\n\n",
                result->captures, capture.runs(), c.wallSeconds() - t0);
  std::string notes;
  for (const auto& d : result->projectors)
    if (!d.calibrated) notes += "- " + d.name + " not calibrated: " + d.detail + "\n";
  c.report.section("Calibration against the true devices",
                   head + errors->markdown() + (notes.empty() ? "" : "\n" + notes));
  return {};
}

}  // namespace procam::host
