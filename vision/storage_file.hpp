#pragma once
// Files read through OpenCV's FileStorage (calibrations in every layout, sequence layouts, unit
// calibrations), bounded before OpenCV sees them: read with readInputFile (a regular file within
// its kind's size), refused when they hold a NUL byte, nest deeper than kMaxNestingDepth, or
// hold a second YAML document OpenCV's parser would loop on, then parsed from memory by the parser
// OpenCV (4.6) picks on reading whatever the name or the flags say: the one the first bytes
// name, "%YAML", "<?xml" or "{" (after a UTF-8 byte-order mark). A syntax error comes back as
// "PATH:LINE: ..." in procam's words, never as OpenCV's text.
#include <expected>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core/persistence.hpp>

#include "vision/input_file.hpp"

namespace procam::vision {

// `expected` is what the caller reads ("a calibration file (OpenCV FileStorage YAML, XML or
// JSON)"); it ends every message.
std::expected<cv::FileStorage, std::string> openStorageFile(const std::filesystem::path& path,
                                                            InputKind kind,
                                                            const std::string& expected);

// The same checks on text already in memory (`name` stands for the file in messages).
std::expected<cv::FileStorage, std::string> openStorageText(const std::string& text,
                                                            const std::string& name,
                                                            const std::string& expected);

// An "!!opencv-matrix" node into `out`. OpenCV allocates what the node's rows and cols claim
// before it counts the data (a 1 KiB calibration claiming 65536 x 32768 doubles asked for
// 16 GiB; found by fuzz_calibration), so the claim is checked first: rows and cols not negative
// and no more elements than the node holds values. False, with `out` empty, when the node is not
// such a matrix or OpenCV refuses it.
bool readMatrix(const cv::FileNode& node, cv::Mat& out);

}  // namespace procam::vision
