#pragma once
// The calibrate and scan stages of hardware mode, on any unit (unit::PlanRunner: the hardware
// unit on its devices; tests also pass it hw/sim's office behind the same drivers). The same
// library calls as the simulated job's stages (job_calibrate.cpp, job_scan.cpp): planes shown
// through RigPlaneCapture, unit::calibrateUnit, unit::scanProjector, unit::SurfaceModel. What
// differs is what the result is compared with: there is no truth on a unit, so the reports give
// the calibration's own residuals and the model's coverage.
#include <expected>
#include <functional>
#include <string>
#include <vector>

#include "firmware_host/daemon/output_dir.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "firmware_host/unit/plan_runner.hpp"
#include "vision/camera_model.hpp"

namespace procam::host {

using StageProgress = std::function<void(const std::string&)>;

struct HardwareCalibrateOptions {
  // Camera 0's surveyed world -> camera pose; the identity makes camera 0's frame the world
  // (the unit file's viewer position is then in camera 0's frame too).
  vision::Pose camera0_world_to_device;
  StageProgress progress;
};

struct HardwareCalibration {
  unit::UnitCalibrationResult result;
  int capture_runs = 0;
  std::string markdown;  // the report's section: per-device RMS, views, how or why not
};

// Calibrates through RigPlaneCapture over `unit` with the technician's `session`, writes
// calib.yml (unit_calibration_io.hpp's format) into `out` and returns the report section.
std::expected<HardwareCalibration, std::string> calibrateOnUnit(
    unit::PlanRunner& unit, const unit::BoardSession& session,
    const HardwareCalibrateOptions& options, const OutputDir& out);

struct HardwareScan {
  unit::SurfaceModel model;
  int projectors = 0;  // scanned
  int planes = 0;      // shown, each captured by every camera
  std::string markdown;
};

// Every calibrated projector's Gray-coded columns and rows through RigPlaneCapture over `unit`
// (decoded as the hidden scanning decodes: scanOptions()), the surface model of every calibrated
// pair; writes model.ply and depth_CAMERA.png (16-bit, millimetres along the camera's axis, 0
// where the model has no point) into `out`.
std::expected<HardwareScan, std::string> scanOnUnit(unit::PlanRunner& unit,
                                                    const unit::UnitCalibration& calibration,
                                                    const OutputDir& out,
                                                    const StageProgress& progress = {});

// The calibration file's devices against the unit's (names and counts), before anything runs.
std::expected<void, std::string> checkCalibrationForUnit(const unit::UnitCalibration& calibration,
                                                         const hw::UnitDescription& unit,
                                                         const std::string& file);

}  // namespace procam::host
