#include "vision/storage_matrix.hpp"

#include <cmath>

#include "vision/calib_format.hpp"
#include "vision/storage_file.hpp"

namespace procam::vision {
namespace {

// FileStorage's letters for the element types, as a reader would write them in `dt`.
std::string elementTypeName(int depth) {
  switch (depth) {
    case CV_8U:
      return "'u' (8-bit unsigned integers)";
    case CV_8S:
      return "'c' (8-bit signed integers)";
    case CV_16U:
      return "'w' (16-bit unsigned integers)";
    case CV_16S:
      return "'s' (16-bit signed integers)";
    case CV_32S:
      return "'i' (32-bit integers)";
    case CV_16F:
      return "'h' (16-bit floating point)";
    default:
      return detail::format("type {}", depth);
  }
}

}  // namespace

std::expected<cv::Mat, std::string> readRealMatrix(const cv::FileNode& node) {
  cv::Mat m;
  if (!readMatrix(node, m)) m.release();  // its claimed size checked before OpenCV allocates
  if (m.empty())
    return std::unexpected(
        "is not a matrix, expected an opencv-matrix with rows, cols, dt and data");
  if (m.channels() != 1)
    return std::unexpected(
        detail::format("has {} channels, expected a single-channel matrix (dt 'd')", m.channels()));
  if (m.depth() != CV_64F && m.depth() != CV_32F)
    return std::unexpected(detail::format(
        "has element type {}, expected 'd' or 'f' (floating point): an integer type rounds "
        "or clamps the values as they are read",
        elementTypeName(m.depth())));
  cv::Mat d;
  m.convertTo(d, CV_64F);
  for (int i = 0; i < static_cast<int>(d.total()); ++i)
    if (!std::isfinite(d.at<double>(i)))
      return std::unexpected(
          detail::format("has a non-finite entry ({}) at index {}", d.at<double>(i), i));
  return d;
}

}  // namespace procam::vision
