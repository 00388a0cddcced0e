// The scan stage: every calibrated projector shows its Gray-coded columns and rows in turn
// (through the executive and drivers), the cameras' decoded maps become the surface model, and
// the model's depth is compared per surface with the simulation's truth. People may walk through
// the scan: pixels that changed during their projector's set, or after it while the others were
// scanned, are dropped from the maps (plane_scan.hpp) and the report says how many.
#include <cstdio>

#include "firmware_host/daemon/scan_projectors.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"

namespace procam::host {

std::expected<void, std::string> runScanStage(JobContext& c) {
  const double t0 = c.wallSeconds();
  const auto& calib = *c.calibration;
  // A signal ends the capture in progress after its current frame.
  unit::RigPlaneCapture capture(*c.unit, {.stop = stopRequested});
  // Projectors scanned of those calibrated, counted as each one's scan begins.
  std::int64_t to_scan = 0, scanning = 0;
  for (const auto& p : calib.projectors) to_scan += p.calibrated ? 1 : 0;
  auto scanned_sets = scanCalibratedProjectors(
      capture, calib,
      [&](const std::string& what) {
        c.progress.count("scan", "projector", scanning++, to_scan);
        c.progress.update("scan", what);
      },
      stopRequested);
  if (!scanned_sets) return std::unexpected(scanned_sets.error());
  const auto& [scans, maps, scanned, planes, decoded, dropped, dropped_later] = *scanned_sets;
  c.progress.update("scan", "building the surface model");
  auto model = unit::SurfaceModel::create(calib);
  if (!model) return std::unexpected("scan: " + model.error());
  if (auto r = model->build(maps); !r) return std::unexpected("scan: model: " + r.error());
  c.model = std::move(*model);
  auto ply = c.out.writeWith(
      "model.ply", [&](const std::filesystem::path& tmp) { return c.model->writePly(tmp); });
  if (!ply) return std::unexpected(ply.error());

  std::vector<unit::DepthErrorReport> reports;
  std::string pictures;
  for (int cam = 0; cam < static_cast<int>(calib.cameras.size()); ++cam) {
    auto rep = unit::depthErrorInSimulation(c.unit->light(), cam, c.model->worldPoints(cam));
    if (!rep) return std::unexpected("scan: depth truth: " + rep.error());
    const std::string file =
        "depth_error_" + calib.cameras[static_cast<std::size_t>(cam)].name + ".png";
    auto png = c.out.writeWith(file, [&](const std::filesystem::path& tmp) {
      return unit::writeDepthErrorPng(tmp, rep->error_mm, 5.0);
    });
    if (!png) return std::unexpected(png.error());
    reports.push_back(std::move(*rep));
  }
  const auto surface = c.model->surface();
  char head[320];
  std::snprintf(head, sizeof head,
                "%d projectors scanned (%d planes, each captured by every camera through the "
                "executive and drivers), %zu camera-projector maps, mesh of %zu triangles, %.1f s "
                "wall. Written: model.ply.\n\nDepth error of the model against the simulation's "
                "truth, per surface, at the 640x480 cameras (pixels on depth edges apart):\n\n",
                scanned, planes, maps.size(), surface ? surface->triangles.faces.size() : 0,
                c.wallSeconds() - t0);
  char motion_head[768];
  std::snprintf(
      motion_head, sizeof motion_head,
      "\nMotion: people walk through the scan (they stood still only while the board was "
      "calibrated). Each projector showed its white and black again after its codes, and "
      "once more after every projector had been scanned; of %zu decoded camera pixels "
      "(all pairs), %zu were dropped because they changed during their projector's set "
      "(references differ, or a code outside them, beyond %.0f sigma of the camera's noise, "
      "measured from the first code plane against the references) and %zu because they changed "
      "later in the scan.\n",
      decoded, dropped, scanOptions().motion.k_sigma, dropped_later);
  std::string motion = motion_head;
  for (const auto& scan : scans)
    for (std::size_t cam = 0; cam < scan.motion.size(); ++cam)
      motion += "- " + calib.projectors[static_cast<std::size_t>(scan.projector)].name + " / " +
                calib.cameras[cam].name + ": " + scan.motion[cam].summary() + "\n";
  c.report.section("Scan and surface model", head + unit::depthErrorTable(reports) + motion);
  for (const auto& rep : reports)
    c.report.pictureFile("depth_error_" + rep.camera + ".png",
                         "Depth error seen from " + rep.camera +
                             " (blue nearer, red farther than the truth; +-5 mm full scale)");
  return {};
}

}  // namespace procam::host
