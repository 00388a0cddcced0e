#pragma once
// Writing triangulated results in formats users already have tools for: organised point maps and
// depth as 32-bit float TIFF (NaN invalid), point clouds as binary little-endian PLY. Every file is
// written to a temporary name beside the target and renamed, so a failure leaves nothing behind.
#include <expected>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace procam::vision {

// points: CV_32FC3 organised map (camera frame, mm).
std::expected<void, std::string> writePointMapTiff(const std::filesystem::path& path,
                                                   const cv::Mat& points);
// The Z channel of a point map as CV_32F TIFF.
std::expected<void, std::string> writeDepthTiff(const std::filesystem::path& path,
                                                const cv::Mat& points);

struct PlyExtras {
  const cv::Mat* colour = nullptr;       // CV_8UC3 (BGR, as OpenCV loads) or CV_8UC1, camera size
  const cv::Mat* reflectance = nullptr;  // CV_32F, camera size: property "reflectance"
  const cv::Mat* ray_gap = nullptr;      // CV_32F mm, camera size: property "ray_gap"
};
// Writes the valid (finite) points of an organised map as binary PLY: x y z float, then
// red green blue uchar, reflectance float and ray_gap float when given. Returns the point count.
std::expected<std::size_t, std::string> writePly(const std::filesystem::path& path,
                                                 const cv::Mat& points,
                                                 const PlyExtras& extras = {});

}  // namespace procam::vision
