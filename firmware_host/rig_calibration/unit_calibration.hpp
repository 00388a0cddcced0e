#pragma once
// What the unit knows about its devices after calibration: every camera's and projector's lens
// and its pose in the unit's world frame. The world frame is the installation's (millimetres,
// the room's south-west floor corner): the unit anchors it through the surveyed mounting pose of
// its first camera, so the tracker's eye positions and the model share one frame.
#include <expected>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "firmware_host/unit/plane_capture.hpp"
#include "hw/unit_description.hpp"
#include "vision/calib_board.hpp"
#include "vision/calib_rig_bundle.hpp"
#include "vision/camera_model.hpp"

namespace procam::unit {

struct DeviceCalibration {
  std::string name;
  vision::CameraModel model;
  vision::Pose world_to_device;  // X_device = R X_world + T
  double rms_px = std::numeric_limits<double>::quiet_NaN();
  bool calibrated = false;  // false: not seen well enough to calibrate (the unit leaves it dark)
};

struct UnitCalibration {
  std::vector<DeviceCalibration> cameras;     // in the unit description's order
  std::vector<DeviceCalibration> projectors;  // in the unit description's order

  // Camera c and projector p as one calibrated pair (X_proj = R X_cam + T), for triangulation.
  vision::ProCamRig rig(int camera, int projector) const {
    const auto& c = cameras[static_cast<std::size_t>(camera)];
    const auto& p = projectors[static_cast<std::size_t>(projector)];
    vision::ProCamRig r;
    r.camera = c.model;
    r.projector = p.model;
    r.cam_to_proj = c.world_to_device.inverse().then(p.world_to_device);
    r.camera_rms_px = c.rms_px;
    r.projector_rms_px = p.rms_px;
    return r;
  }
};

// ---- Calibrating a unit (procamd's calibrate mode) ----------------------------------------
//
// The technician holds a chessboard at poses in each projector's light; at each pose the unit
// shows white, black and the Gray-coded columns and rows (the finest bits with their
// complements) on that projector alone and every camera captures each plane. Then:
//  1. every camera's intrinsics from all the poses it saw the board at (the white frame lights
//     the board; vision::calibrateCamera), with the corners refined along the board's grid
//     lines under the lens just fitted and the lens fitted again (unit_calibration_corners.hpp);
//  2. every camera-projector pair with enough shared views: dense correspondences and
//     vision::calibrateProCam with its joint refinement;
//  3. one world frame: camera 0 sits at its surveyed mounting pose (measured when the unit was
//     installed); the other cameras through board poses they saw together with camera 0
//     (cv::stereoCalibrate with the lenses held, from the board-frame average; else through a
//     projector both calibrated with); each projector through the pair with the most views,
//     then camera 0's, then the smallest joint projector RMS;
//  4. the joint refinement of the whole unit (unit_calibration_refine.hpp): one bundle
//     adjustment over every device, lens and board pose, from every camera's corners and codes.
// A device without enough views is reported as not calibrated, with the reason.

// The technician: how many poses are planned for each projector and how to hold the board at
// one of them. Calibration never sees the poses themselves.
struct BoardSession {
  vision::BoardSpec board;
  std::vector<int> views;             // per projector (unit order): poses planned, 0 for none
  std::vector<std::string> no_views;  // per projector: why none (when views is 0)
  std::function<std::expected<void, std::string>(int projector, int view)> place;
  // Poses for the cameras' lenses alone (close to the cameras, all over their images): the
  // projector whose white frame lights each one, and how to hold the board there.
  std::vector<int> intrinsics_views;
  std::function<std::expected<void, std::string>(int view)> place_intrinsics;
};

struct UnitCalibrationOptions {
  vision::Pose camera0_world_to_device;  // the surveyed mounting pose of camera 0
  int step = 2;                          // projector pixels per code stripe (both axes)
  // The finest bits of each axis shown with their complement as well (16: all of them); the
  // coarser ones are decided against the white/black midpoint. 2 gives 24 planes a pose
  // instead of 38 (493 instead of 773 in the shipped office) but up to 13% more decoding
  // error and twice the desk projector's rotation error (docs/unit_calibration.md): all by
  // default.
  int complement_bits = 16;
  // Extra cv::calibrateCamera flags for the cameras (e.g. cv::CALIB_FIX_K3). None by default:
  // fixing k3 changed the shipped office's figures by under 0.05 px, so the lens keeps it.
  int camera_flags = 0;
  // Rounds of corner refinement along the board's grid lines, each followed by the lens fit
  // again (unit_calibration_corners.hpp); 0 keeps the detector's corners.
  int corner_refinement_rounds = 2;
  bool subpixel = true;          // sub-stripe decoding (vision/subpixel.hpp)
  double shadow_threshold = 10;  // white - black, capture levels
  int min_pair_views = 3;        // board poses a camera-projector pair needs
  int sample_stride = 4;         // dense correspondences: every Nth camera pixel
  // Step 4 (docs/unit_calibration.md); off leaves the pairwise result.
  bool joint_refinement = true;
  vision::BundleOptions refinement;
  std::function<void(const std::string&)> progress;  // one line per view and per stage
  // After each board pose is captured and decoded: poses done of all planned (coded and lens
  // views together), for a count with an estimate of the time left.
  std::function<void(int done, int total)> poses_done;
  // Asked before each board pose; true stops the calibration there (an error saying so, nothing
  // calibrated): a signal's clean stop.
  std::function<bool()> stop;
};

struct DeviceReport {
  std::string name;
  bool calibrated = false;
  std::string detail;  // how it was calibrated, or why not
  int views = 0;       // board poses used
};

struct UnitCalibrationResult {
  UnitCalibration calibration;
  UnitCalibration unrefined;        // before step 4 (the same as `calibration` without it)
  bool refined = false;             // step 4 ran and its result is in `calibration`
  vision::BundleResult refinement;  // its figures (when refined)
  std::string refinement_error;     // why step 4 did not run or failed (the pairwise result stands)
  // Step 4's problem (the captures' corners and codes, started from the pairwise result), so
  // that it can be solved again with other options on the same captures.
  vision::BundleProblem refinement_problem;
  std::vector<DeviceReport> cameras, projectors;
  int captures = 0;  // planes shown (each captured by every camera)
};

// Puts a refinement of result.refinement_problem into `result`: the refined lenses and poses
// over `result.unrefined`, the figures into `result.refinement`.
void applyRefinement(vision::BundleResult refinement, UnitCalibrationResult& result);

std::expected<UnitCalibrationResult, std::string> calibrateUnit(
    PlaneCapture& capture, const hw::UnitDescription& unit, const BoardSession& session,
    const UnitCalibrationOptions& options);

}  // namespace procam::unit
