#pragma once
// A unit's calibration on disk: OpenCV FileStorage YAML, readable by cv::FileStorage and the
// tools people already have. Layout (docs/unit_calibration.md has an example):
//
//   unit: default
//   cameras:                       # in the unit description's order
//     - name: cam_left
//       calibrated: 1
//       image_width: 640
//       image_height: 480
//       camera_matrix: !!opencv-matrix ...       3x3
//       distortion_coefficients: !!opencv-matrix 1x4, 1x5 or 1x8
//       rms: 0.12                               reprojection RMS, px
//       R: !!opencv-matrix ...                  3x3, world -> device: X_dev = R X_world + T
//       T: !!opencv-matrix ...                  3x1, mm
//   projectors: [ ... the same ... ]
//
// A device with calibrated: 0 carries only its name and image size (the unit leaves it dark).
#include <expected>
#include <filesystem>
#include <string>

#include "firmware_host/rig_calibration/unit_calibration.hpp"

namespace procam::unit {

// Writes to a temporary name beside `path`, then renames it: a failure leaves no half file.
std::expected<void, std::string> writeUnitCalibration(const std::filesystem::path& path,
                                                      const UnitCalibration& calibration,
                                                      const std::string& unit_name);

// Reads and validates every field; the message names the file, the field (cameras[1].R), the
// value and what was expected.
std::expected<UnitCalibration, std::string> readUnitCalibration(const std::filesystem::path& path);

}  // namespace procam::unit
