#pragma once
// Pictures for the console: PNG encoding and false colour for per-pixel maps (decoded columns,
// depth), so a backend hands the server bytes the browser shows as they are.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace procam::console {

// PNG bytes of an 8-bit grey or BGR image (16-bit grey is scaled to 8 bits); nullopt when the
// image is empty or of another type.
std::optional<std::string> encodePng(const cv::Mat& image);
// A CV_32FC1 map (NaN = invalid) in false colour (OpenCV's Turbo map) from lo to hi; invalid
// pixels black. lo >= hi: the map's own finite range.
cv::Mat falseColour(const cv::Mat& map, double lo = 0, double hi = 0);

}  // namespace procam::console
