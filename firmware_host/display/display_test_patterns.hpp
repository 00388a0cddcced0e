#pragma once
// Installation test patterns a projector shows instead of the rendered content (the console's
// per-projector override): for focusing, aligning and checking overlaps by eye. Each is a CPU
// image of the projector's size in drive levels (CV_8UC3 BGR, linear light as the packer takes
// it), packed with the plan's slots like rendered content, so the hidden patterns go on.
#include <expected>
#include <span>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace procam::unit {

enum class TestPattern { White, Black, Crosshair, Grid, Checkerboard, GreyRamp, ProjectorNumber };

struct TestPatternOptions {
  int grid_px = 50;     // grid line spacing and checkerboard square size
  int line_px = 2;      // grid and crosshair line width
  int ramp_steps = 16;  // grey ramp: equal steps left to right (0: continuous)
};

// All pattern names in enum order: "white", "black", "crosshair", "grid", "checkerboard",
// "grey_ramp", "projector_number".
std::span<const std::string_view> testPatternNames();
std::string_view testPatternName(TestPattern pattern);
// The console's spelling; the message lists the names when `text` is none of them.
std::expected<TestPattern, std::string> parseTestPattern(std::string_view text);

// The pattern for projector `projector` (0-based; ProjectorNumber draws projector + 1 as large
// digits with a border, so a person can tell the projectors apart on the walls).
cv::Mat makeTestPattern(TestPattern pattern, cv::Size size, int projector,
                        const TestPatternOptions& options = {});

}  // namespace procam::unit
