// The calibrate stage: the technician holds the chessboard at the planned poses, the unit shows
// its codes through the executive and the drivers (RigPlaneCapture) and calibrates every device
// it can; the result is compared with the simulation's true devices.
#include <cstdio>

#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"

namespace procam::host {
namespace {

// The joint refinement's evidence and conditioning per device, and the pairwise calibration's
// errors it started from, so the report shows what the refinement changed.
std::string refinementLines(const unit::UnitCalibrationResult& r,
                            const hw::sim::OfficeWorld& world) {
  if (!r.refined)
    return "\nJoint refinement: not run" +
           (r.refinement_error.empty() ? std::string() : ": " + r.refinement_error) + ".\n";
  const auto& b = r.refinement;
  char line[512];
  std::snprintf(line, sizeof line,
                "\nJoint refinement (bundle adjustment over every device and board pose, "
                "docs/unit_calibration.md): %zu corners, %zu code samples, %zu outliers dropped, "
                "%d iterations; RMS %.3f px (corners), %.3f projector px (codes).\n\n"
                "| device | views | corners | code samples | RMS px | sigma position mm (along "
                "axis) | sigma rotation deg | corners only: sigma mm / deg |\n"
                "|---|---|---|---|---|---|---|---|\n",
                b.corners, b.codes, b.outliers, b.iterations, b.corner_rms_px, b.code_rms_px);
  std::string s = line;
  auto row = [&](const vision::BundleDeviceReport& d) {
    std::snprintf(line, sizeof line,
                  "| %s | %d | %zu | %zu | %.3f | %.2f (%.2f) | %.4f | %.2f / %.4f |\n",
                  d.name.c_str(), d.views, d.corners, d.codes, d.rms_px, d.sigma_position_mm,
                  d.sigma_depth_mm, d.sigma_rotation_deg, d.sigma_position_corners_only_mm,
                  d.sigma_rotation_corners_only_deg);
    s += line;
  };
  for (const auto& d : b.camera_reports) row(d);
  for (const auto& d : b.projector_reports)
    if (d.codes > 0) row(d);
  unit::UnitCalibrationResult before = r;
  before.calibration = r.unrefined;
  for (auto* list : {&before.cameras, &before.projectors})
    for (auto& d : *list)
      if (d.detail.ends_with("; refined jointly"))
        d.detail.resize(d.detail.size() - std::string("; refined jointly").size());
  if (auto e = unit::compareWithTruth(before, world))
    s += "\nBefore the joint refinement (the pairwise calibration):\n\n" + e->markdown();
  return s;
}

}  // namespace

std::expected<void, std::string> runCalibrateStage(JobContext& c) {
  auto& world = c.unit->world();
  const double t0 = c.wallSeconds();
  // A signal ends the capture in progress after its current frame.
  unit::RigPlaneCapture capture(*c.unit, {.stop = stopRequested});
  c.progress.update("calibrate", "planning board poses");
  const auto poses = unit::planBoardPoses(world, c.board);
  const unit::BoardSession session = unit::simBoardSession(world, c.board, poses);
  unit::UnitCalibrationOptions opt;
  opt.camera0_world_to_device = unit::surveyedCamera0(world);
  opt.progress = [&](const std::string& line) { c.progress.update("calibrate", line); };
  opt.stop = stopRequested;
  opt.poses_done = [&](int done, int total) {
    c.progress.count("calibrate", "board pose", done, total);
  };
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
  c.report.section("Calibration against the true devices", head + errors->markdown() +
                                                               (notes.empty() ? "" : "\n" + notes) +
                                                               refinementLines(*result, world));
  return {};
}

}  // namespace procam::host
