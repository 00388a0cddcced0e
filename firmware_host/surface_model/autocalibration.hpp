#pragma once
// Board-free recalibration of one moved device from the codes it now shows or sees, against the
// surface model (the office did not move, the device did: change detection reports a drift).
//
// Projector: at every camera pixel the model holds the 3D surface point and the new scan decodes
// the projector pixel that now lights it: 3D-2D pairs in the projector's image, solved as a
// perspective-n-point problem with the projector as an inverse camera.
// Camera: each projector cell the model knows (the mean 3D point of the model pixels that decoded
// into it, through the camera's old codes or any other camera's) against the mean pixel of the
// moved camera that now decodes into it: 3D-2D pairs in the camera's image.
// Both: RANSAC over EPnP (Lepetit et al. 2009) for outlier rejection, Levenberg-Marquardt on the
// inliers, then a second pass that re-selects inliers at 3 x the RMS and refines again.
//
// A pose is refused (an error, the device's pairs stay as they were and its next code set is
// tried) when too few correspondences agree with it or they agree loosely: what codes mixed
// from two poses give, when the device moved while its set was shown. Measured on the office
// (tests/firmware_host/surface_model_test.cpp, a projector turned 1 degree): a clean set fits
// at 0.41-0.47 px RMS with 96-99.8 % inliers; a set whose coarsest 5-6 column planes came from
// the old pose keeps 32-52 % inliers, one whose finest 1-3 planes came from the new pose fits
// a pose near the old one at 0.96-1.01 px RMS (0.6-0.85 degree off).
#include <cstddef>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "firmware_host/surface_model/surface_model.hpp"
#include "vision/camera_model.hpp"

namespace procam::unit {

struct AutocalibrationOptions {
  int pixel_step = 2;          // projector: use every n-th camera pixel in x and y
  double cell_px = 2.0;        // camera: projector cell size for the code correspondences
  double ransac_px = 3.0;      // RANSAC inlier threshold (reprojection, device pixels)
  double min_inlier_px = 1.0;  // floor of the second pass's 3 x RMS gate
  std::size_t min_inliers = 100;
  double min_inlier_fraction = 0.6;  // of the correspondences, in the final pass
  double max_rms_px = 0.75;          // over the final inliers
};

struct PoseRecovery {
  vision::Pose world_to_device;
  std::size_t correspondences = 0;
  std::size_t inliers = 0;
  double rms_px = 0;     // over the inliers, in the device's image
  double median_px = 0;  // over all correspondences
  // The change against the pose the model held (what the device moved by).
  double rotation_change_deg = 0;
  double centre_change_mm = 0;
};

// `maps`: new code maps of `projector` (any cameras the model has). The model must hold world
// points for those cameras.
std::expected<PoseRecovery, std::string> recoverProjectorPose(
    const SurfaceModel& model, int projector, std::span<const CodeMaps> maps,
    const AutocalibrationOptions& options = {});

// `maps` (new code maps of `projector`) with every code that disagrees with `world_to_device`
// by more than `gate_px` at a pixel the model has a point for set invalid (NaN): codes of the
// old pose mixed into a set that still gave a good pose (the device moved during the set), or
// an office change at the same moment. Dropped regions come back with the pair's next set
// (SurfaceModel::update takes a region that became valid as a change; isolated pixels stay out,
// as noise does). Pixels the model has no point for are kept. `dropped`, when given, receives
// the count per map.
std::expected<std::vector<CodeMaps>, std::string> codesAgreeingWithPose(
    const SurfaceModel& model, int projector, std::span<const CodeMaps> maps,
    const vision::Pose& world_to_device, double gate_px,
    std::vector<std::size_t>* dropped = nullptr);

// `maps`: new code maps of `camera` (any projectors the model has codes of from some camera).
std::expected<PoseRecovery, std::string> recoverCameraPose(
    const SurfaceModel& model, int camera, std::span<const CodeMaps> maps,
    const AutocalibrationOptions& options = {});

}  // namespace procam::unit
