#pragma once
// The technician's test patterns, as 8-bit grey images of a projector's size. (The unit's own
// generator, firmware_host/unit/display_test_patterns.hpp, did not exist when the console was
// written; this one is the console's until that lands.)
#include <expected>
#include <span>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace procam::console {

// "white", "black", "crosshair", "grid", "checkerboard", "grey_ramp", "number".
std::span<const std::string_view> testPatternNames();
bool isTestPattern(std::string_view name);

// CV_8UC1 of `size`: 255 lit, 0 dark, grey in between (grey_ramp: left 0 to right 255).
// crosshair: 3-pixel lines through the centre plus a border; grid: lines every 1/16 of the width;
// checkerboard: squares of 1/16 of the width, the top-left one lit; number: the projector's
// number (1-based, as printed on the unit's label) large in the middle.
std::expected<cv::Mat, std::string> makeTestPattern(std::string_view name, cv::Size size,
                                                    int projector);

}  // namespace procam::console
