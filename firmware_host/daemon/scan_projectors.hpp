#pragma once
// The scan stage's capture, shared by procamd's simulated job (job_scan.cpp) and hardware mode
// (hardware_stages.cpp): every calibrated projector shows the unit's code set visibly (decoded as
// the hidden scanning decodes it, so the model's reference codes and the later hidden sets
// compare), the references are shown once more at the end (unit::confirmScans: what moved during
// the scan is dropped), and the maps of every calibrated camera-projector pair are collected.
#include <cstddef>
#include <expected>
#include <functional>
#include <string>
#include <vector>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "firmware_host/unit/plane_capture.hpp"

namespace procam::host {

// How the scan stage and the run stage's hidden scanning decode (they must agree).
unit::ScanOptions scanOptions();

struct ProjectorScans {
  std::vector<unit::ProjectorScan> scans;  // per scanned projector
  std::vector<unit::CodeMaps> maps;        // per calibrated (camera, projector) pair
  int scanned = 0;                         // projectors
  int planes = 0;                          // shown, each captured by every camera
  // The motion check's figures over all pairs (plane_scan.hpp's MotionCheck).
  std::size_t decoded = 0, dropped = 0, dropped_later = 0;
};

// Fails when no calibrated camera-projector pair was scanned, and when `stop` (asked before
// each projector) says so: "stopped after K of N projectors" (a signal's clean stop).
std::expected<ProjectorScans, std::string> scanCalibratedProjectors(
    unit::PlaneCapture& capture, const unit::UnitCalibration& calibration,
    const std::function<void(const std::string&)>& progress = {},
    const std::function<bool()>& stop = {});

}  // namespace procam::host
