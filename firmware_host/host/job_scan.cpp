// The scan stage: every calibrated projector shows its Gray-coded columns and rows in turn
// (through the executive and drivers), the cameras' decoded maps become the surface model, and
// the model's depth is compared per surface with the simulation's truth.
#include <cstdio>

#include "firmware_host/host/job_stages.hpp"
#include "firmware_host/unit/depth_truth.hpp"
#include "firmware_host/unit/plane_scan.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"

namespace procam::host {

unit::ScanOptions scanOptions() {
  unit::ScanOptions o;
  o.decode.subpixel = false;  // the hidden sets have no complements to refine from
  return o;
}

std::expected<void, std::string> runScanStage(JobContext& c) {
  const double t0 = c.wallSeconds();
  const auto& calib = *c.calibration;
  unit::RigPlaneCapture capture(*c.unit);
  std::vector<unit::CodeMaps> maps;
  int scanned = 0, planes = 0;
  for (int p = 0; p < static_cast<int>(calib.projectors.size()); ++p) {
    const auto& proj = calib.projectors[static_cast<std::size_t>(p)];
    if (!proj.calibrated) continue;
    c.progress.update("scan", proj.name);
    // Columns and rows, each bit against the white/black midpoint, decoded at the stripe
    // centres: the way the run stage's hidden scanning decodes the unit's code set (its plan
    // carries the 10 column and 10 row bits), so the model's reference codes and the later sets
    // compare.
    auto spec = unit::defaultScanCode(proj.model.size);
    if (!spec) return std::unexpected("scan: " + proj.name + ": " + spec.error());
    auto frames = vision::parseLayout(unit::kFastScanLayout, *spec);
    if (!frames) return std::unexpected("scan: " + proj.name + ": " + frames.error());
    auto scan = unit::scanProjector(capture, p, *spec, *frames, scanOptions());
    if (!scan) return std::unexpected("scan: " + scan.error());
    planes += static_cast<int>(frames->size());
    ++scanned;
    for (int cam = 0; cam < static_cast<int>(scan->cameras.size()); ++cam) {
      if (!calib.cameras[static_cast<std::size_t>(cam)].calibrated) continue;
      const auto& r = scan->cameras[static_cast<std::size_t>(cam)];
      maps.push_back({cam, p, r.col, r.row});
    }
  }
  if (maps.empty()) return std::unexpected("scan: no calibrated camera-projector pair to scan");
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
  c.report.section("Scan and surface model", head + unit::depthErrorTable(reports));
  for (const auto& rep : reports)
    c.report.pictureFile("depth_error_" + rep.camera + ".png",
                         "Depth error seen from " + rep.camera +
                             " (blue nearer, red farther than the truth; +-5 mm full scale)");
  return {};
}

}  // namespace procam::host
