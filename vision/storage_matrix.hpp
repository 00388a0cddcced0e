#pragma once
// A real-valued matrix from an OpenCV FileStorage node, checked before anyone uses it. OpenCV
// reads `data` into the element type `dt` names and saturates or truncates on the way: a camera
// matrix written with `dt: u` came back with every focal length squashed to 255 and was used
// (median ray gap 511 mm). Calibrations are real numbers, so only `f` and `d` are accepted.
#include <expected>
#include <string>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/persistence.hpp>

namespace procam::vision {

// The node's matrix as CV_64F, or what is wrong with it, starting with a verb ("is not a
// matrix, expected ...", "has element type 'u' ...", "has a non-finite entry ..."); the caller
// puts the file and field in front.
std::expected<cv::Mat, std::string> readRealMatrix(const cv::FileNode& node);

}  // namespace procam::vision
