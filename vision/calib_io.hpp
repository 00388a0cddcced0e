#pragma once
// Calibration files. procam writes OpenCV FileStorage YAML (readable by cv::FileStorage and by
// OpenCV's own samples) and reads the layouts other tools write. The layout is recognised from its
// keys; a file that matches none is refused with the keys each layout expects.
//
// Layouts (docs/calibration.md has examples):
//  - kProcamRig: maps `camera` and `projector`, each with `camera_matrix`,
//    `distortion_coefficients`, `image_width`, `image_height`, `rms`; top-level `R`, `T`
//    (X_proj = R X_cam + T, mm) and `rms` (joint). Written by procam calibrate.
//  - kOpenCvCamera: one device at the top level: `camera_matrix`, `distortion_coefficients`,
//    `image_width`, `image_height`, optional `rms` or `avg_reprojection_error` (OpenCV's
//    calibration sample writes this).
//  - kProcamCalibrationSample: the shared sample's calibration_result.xml (kamino410/
//    procam-calibration): `img_shape` (height, width of the camera), `rms`, `cam_int`, `cam_dist`,
//    `proj_int`, `proj_dist`, `roration` (sic), `translation`. The projector size is not stored.
//  - kKcKp: `Kc`, `kc`, `Kp`, `kp`, `Rp`, `Tp` (X_proj = Rp X_cam + Tp), `frameWidth`,
//    `frameHeight` (camera), `screenResX`, `screenResY` (projector), optional `cam_error`,
//    `proj_error`, `stereo_error` (SLStudio's calibration file).
#include <expected>
#include <filesystem>
#include <string>

#include "vision/camera_model.hpp"

namespace procam::vision {

enum class CalibrationLayout { kProcamRig, kOpenCvCamera, kProcamCalibrationSample, kKcKp };

const char* layoutName(CalibrationLayout layout);

struct LoadedCalibration {
  CalibrationLayout layout = CalibrationLayout::kProcamRig;
  ProCamRig rig;  // for kOpenCvCamera only rig.camera is meaningful
  bool has_projector = true;
};

// Reads any known layout and validates every matrix (finite, non-singular, R a rotation).
std::expected<LoadedCalibration, std::string> readCalibration(const std::filesystem::path& path);
// A projector-camera rig; refuses camera-only files.
std::expected<ProCamRig, std::string> readRigCalibration(const std::filesystem::path& path);

// Writes kProcamRig / kOpenCvCamera YAML to a temporary name beside `path`, then renames it, so a
// failure leaves no half-written file. The rig is validated first.
std::expected<void, std::string> writeRigCalibration(const std::filesystem::path& path,
                                                     const ProCamRig& rig);
std::expected<void, std::string> writeCameraCalibration(const std::filesystem::path& path,
                                                        const CameraModel& camera, double rms_px);

}  // namespace procam::vision
