#include "firmware_host/daemon/scan_projectors.hpp"

namespace procam::host {

unit::ScanOptions scanOptions() {
  unit::ScanOptions o;
  o.decode.subpixel = false;  // the hidden sets have no complements to refine from
  return o;
}

std::expected<ProjectorScans, std::string> scanCalibratedProjectors(
    unit::PlaneCapture& capture, const unit::UnitCalibration& calib,
    const std::function<void(const std::string&)>& progress, const std::function<bool()>& stop) {
  ProjectorScans out;
  const unit::ScanOptions options = scanOptions();
  int to_scan = 0;
  for (const auto& proj : calib.projectors) to_scan += proj.calibrated ? 1 : 0;
  for (int p = 0; p < static_cast<int>(calib.projectors.size()); ++p) {
    const auto& proj = calib.projectors[static_cast<std::size_t>(p)];
    if (!proj.calibrated) continue;
    if (stop && stop())
      return std::unexpected("scan: stopped after " + std::to_string(out.scanned) + " of " +
                             std::to_string(to_scan) + " projectors, no model built");
    if (progress) progress(proj.name);
    // Columns and rows, each bit against the white/black midpoint, decoded at the stripe
    // centres: the way the hidden scanning decodes the unit's code set (its plan carries the 10
    // column and 10 row bits).
    auto spec = unit::defaultScanCode(proj.model.size);
    if (!spec) return std::unexpected("scan: " + proj.name + ": " + spec.error());
    auto frames = vision::parseLayout(unit::kFastScanLayout, *spec);
    if (!frames) return std::unexpected("scan: " + proj.name + ": " + frames.error());
    auto scan = unit::scanProjector(capture, p, *spec, *frames, options);
    if (!scan && stop && stop())
      return std::unexpected("scan: stopped after " + std::to_string(out.scanned) + " of " +
                             std::to_string(to_scan) + " projectors, no model built (" + proj.name +
                             ": " + scan.error() + ")");
    if (!scan) return std::unexpected("scan: " + scan.error());
    out.planes += static_cast<int>(frames->size() + (scan->motion.empty() ? 0 : 2));
    ++out.scanned;
    out.scans.push_back(std::move(*scan));
  }
  if (progress) progress("references again: what changed since each projector's set");
  if (auto r = unit::confirmScans(capture, out.scans, options); !r)
    return std::unexpected("scan: " + r.error() + (stop && stop() ? ", no model built" : ""));
  if (options.motion.enabled) out.planes += 2 * out.scanned;
  for (const auto& scan : out.scans)
    for (int cam = 0; cam < static_cast<int>(scan.cameras.size()); ++cam) {
      if (!calib.cameras[static_cast<std::size_t>(cam)].calibrated) continue;
      const auto& r = scan.cameras[static_cast<std::size_t>(cam)];
      out.maps.push_back({cam, scan.projector, r.col, r.row});
      if (static_cast<std::size_t>(cam) < scan.motion.size()) {
        const auto& m = scan.motion[static_cast<std::size_t>(cam)];
        out.decoded += m.decoded;
        out.dropped += m.dropped;
        out.dropped_later += m.dropped_later;
      }
    }
  if (out.maps.empty())
    return std::unexpected(
        "scan: no calibrated camera-projector pair: expected a calibration with at least one "
        "camera and one projector calibrated");
  return out;
}

}  // namespace procam::host
