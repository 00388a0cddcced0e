#include "firmware_host/daemon/hardware_stages.hpp"

#include <cmath>
#include <cstdio>

#include "firmware_host/daemon/numbers_text.hpp"
#include "firmware_host/daemon/scan_projectors.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"

namespace procam::host {
namespace {

void deviceRows(std::string& md, const std::vector<unit::DeviceReport>& reports,
                const std::vector<unit::DeviceCalibration>& devices, const char* kind) {
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const auto& r = reports[i];
    const auto& d = devices[i];
    md += "| " + r.name + " | " + kind + " | " + (r.calibrated ? "yes" : "no") + " | " +
          std::to_string(r.views) + " | " +
          (d.calibrated && std::isfinite(d.rms_px) ? formatNumbers("%.3f", d.rms_px)
                                                   : std::string("-")) +
          " | " + r.detail + " |\n";
  }
}

}  // namespace

std::expected<void, std::string> checkCalibrationForUnit(const unit::UnitCalibration& calib,
                                                         const hw::UnitDescription& unit,
                                                         const std::string& file) {
  if (calib.cameras.size() != unit.cameras.size() ||
      calib.projectors.size() != unit.projectors.size())
    return std::unexpected("--calib " + file + ": has " + std::to_string(calib.cameras.size()) +
                           " camera(s) and " + std::to_string(calib.projectors.size()) +
                           " projector(s): expected the unit's (" + unit.source_file +
                           "): " + std::to_string(unit.cameras.size()) + " and " +
                           std::to_string(unit.projectors.size()));
  for (std::size_t c = 0; c < unit.cameras.size(); ++c)
    if (calib.cameras[c].name != unit.cameras[c].name)
      return std::unexpected("--calib " + file + ": camera " + std::to_string(c) + " '" +
                             calib.cameras[c].name + "': expected the unit's '" +
                             unit.cameras[c].name + "'");
  for (std::size_t p = 0; p < unit.projectors.size(); ++p)
    if (calib.projectors[p].name != unit.projectors[p].name)
      return std::unexpected("--calib " + file + ": projector " + std::to_string(p) + " '" +
                             calib.projectors[p].name + "': expected the unit's '" +
                             unit.projectors[p].name + "'");
  return {};
}

std::expected<HardwareCalibration, std::string> calibrateOnUnit(unit::PlanRunner& unit,
                                                                const unit::BoardSession& session,
                                                                const HardwareCalibrateOptions& o,
                                                                const OutputDir& out) {
  unit::RigPlaneCapture capture(unit);
  unit::UnitCalibrationOptions opt;
  opt.camera0_world_to_device = o.camera0_world_to_device;
  opt.progress = o.progress;
  auto result = unit::calibrateUnit(capture, unit.unit(), session, opt);
  if (!result) return std::unexpected("calibrate: " + result.error());
  auto written = out.writeWith("calib.yml", [&](const std::filesystem::path& tmp) {
    return unit::writeUnitCalibration(tmp, result->calibration, unit.unit().name);
  });
  if (!written) return std::unexpected(written.error());
  HardwareCalibration hc{std::move(*result), capture.runs(), {}};
  std::string& md = hc.markdown;
  md = formatNumbers(
           "%.0f planes shown through the executive and the drivers (%.0f capture runs), board ",
           hc.result.captures, hc.capture_runs) +
       session.board.describe() + ". Written: calib.yml (OpenCV FileStorage).\n\n";
  md += "| device | kind | calibrated | board views | RMS (px) | how, or why not |\n";
  md += "|---|---|---|---|---|---|\n";
  deviceRows(md, hc.result.cameras, hc.result.calibration.cameras, "camera");
  deviceRows(md, hc.result.projectors, hc.result.calibration.projectors, "projector");
  return hc;
}

std::expected<HardwareScan, std::string> scanOnUnit(unit::PlanRunner& unit,
                                                    const unit::UnitCalibration& calib,
                                                    const OutputDir& out,
                                                    const StageProgress& progress) {
  unit::RigPlaneCapture capture(unit);
  auto scanned_sets = scanCalibratedProjectors(capture, calib, progress);
  if (!scanned_sets) return std::unexpected(scanned_sets.error());
  const auto& maps = scanned_sets->maps;
  const int scanned = scanned_sets->scanned, planes = scanned_sets->planes;
  if (progress) progress("building the surface model");
  auto model = unit::SurfaceModel::create(calib);
  if (!model) return std::unexpected("scan: " + model.error());
  if (auto r = model->build(maps); !r) return std::unexpected("scan: model: " + r.error());
  auto ply = out.writeWith("model.ply",
                           [&](const std::filesystem::path& tmp) { return model->writePly(tmp); });
  if (!ply) return std::unexpected(ply.error());

  std::string md = formatNumbers(
      "%.0f projector(s) scanned (%.0f planes, each captured by every camera "
      "through the executive and the drivers), %.0f camera-projector maps",
      scanned, planes, static_cast<double>(maps.size()));
  const auto surface = model->surface();
  md += formatNumbers(", mesh of %.0f triangles. Written: model.ply.\n\n",
                      surface ? static_cast<double>(surface->triangles.faces.size()) : 0.0);
  md += "| camera | pixels with a model point | of the image | depth range (mm) | file |\n";
  md += "|---|---|---|---|---|\n";
  for (int cam = 0; cam < static_cast<int>(calib.cameras.size()); ++cam) {
    const std::string& name = calib.cameras[static_cast<std::size_t>(cam)].name;
    const cv::Mat& pts = model->cameraPoints(cam);
    if (pts.empty()) continue;
    cv::Mat depth(pts.size(), CV_16UC1, cv::Scalar(0));
    std::size_t n = 0;
    double lo = 1e300, hi = 0;
    for (int y = 0; y < pts.rows; ++y)
      for (int x = 0; x < pts.cols; ++x) {
        const float z = pts.at<cv::Vec3f>(y, x)[2];
        if (!std::isfinite(z) || z <= 0) continue;
        depth.at<std::uint16_t>(y, x) =
            static_cast<std::uint16_t>(std::min(65535.0, std::round(static_cast<double>(z))));
        lo = std::min(lo, static_cast<double>(z));
        hi = std::max(hi, static_cast<double>(z));
        ++n;
      }
    const std::string file = "depth_" + name + ".png";
    if (auto r = out.writePng(file, depth); !r) return std::unexpected(r.error());
    md += "| " + name + " | " + std::to_string(n) + " | " +
          formatNumbers("%.1f %%",
                        100.0 * static_cast<double>(n) / static_cast<double>(pts.total())) +
          " | " + (n ? formatNumbers("%.0f - %.0f", lo, hi) : std::string("-")) + " | " + file +
          " |\n";
  }
  md +=
      "\nDepth PNGs: 16-bit, millimetres along each camera's axis, 0 where the model has no "
      "point.\n";
  return HardwareScan{std::move(*model), scanned, planes, std::move(md)};
}

}  // namespace procam::host
