#pragma once
// Files of the surface-model programs that are not PLY/OBJ: organised point maps (3-channel
// 32-bit float TIFF, NaN invalid, as triangulation writes them) and report pictures.
#include <expected>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace procam::vision {

// CV_32FC3; the message names the file and what it holds instead.
std::expected<cv::Mat, std::string> readPointMap(const std::filesystem::path& path);

// Any image OpenCV can encode by extension (PNG for reports), written atomically.
std::expected<void, std::string> writeImageAtomically(const std::filesystem::path& path,
                                                      const cv::Mat& image);

}  // namespace procam::vision
