#pragma once
// The simulated office's side of the calibrate mode: the technician who holds the chessboard at
// the planned poses (calibration_board_poses.hpp), camera 0's surveyed mounting pose, and the
// error report of a calibration against the simulation's true devices.
#include <algorithm>
#include <cmath>
#include <expected>
#include <string>
#include <vector>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "hw/sim/office_world.hpp"

namespace procam::unit {

// A BoardSession whose place() and place_intrinsics() move the board object to the planned
// poses (the session keeps its own copy of them; `world` must outlive it). Without lens poses
// given, it plans them (planIntrinsicsPoses): the board must then be parked.
BoardSession simBoardSession(hw::sim::OfficeWorld& world, const SimChessboard& board,
                             const std::vector<ProjectorBoardPoses>& poses);
BoardSession simBoardSession(hw::sim::OfficeWorld& world, const SimChessboard& board,
                             const std::vector<ProjectorBoardPoses>& poses,
                             const std::vector<IntrinsicsBoardPose>& lens_poses);

// What the installer measured when the unit was hung: camera 0's world -> camera pose. In the
// simulation that is the true pose of the installation's first camera.
vision::Pose surveyedCamera0(const hw::sim::OfficeWorld& world);

struct DeviceError {
  std::string name;
  bool projector = false;
  bool calibrated = false;
  std::string detail;             // how calibrated, or why not
  double fx_pct = 0, fy_pct = 0;  // signed focal length errors, percent of the truth
  double principal_px = 0;        // distance of the principal point from the true one
  double position_mm = 0;         // distance of the device's centre from the true one
  double rotation_deg = 0;        // angle of the rotation between estimate and truth
  double rms_px = 0;              // the calibration's own reprojection RMS
  double focalPct() const { return std::max(std::abs(fx_pct), std::abs(fy_pct)); }
};

struct CalibrationErrorReport {
  std::vector<DeviceError> devices;  // cameras, then projectors, in the unit's order
  // A markdown table (for the run's report.md), one row per device.
  std::string markdown() const;
};

// Compares each device by name with the world's true one; fails naming a device the world lacks.
std::expected<CalibrationErrorReport, std::string> compareWithTruth(
    const UnitCalibrationResult& result, const hw::sim::OfficeWorld& world);

}  // namespace procam::unit
