#include "firmware_host/display/display_test_patterns.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace procam::unit {
namespace {

constexpr std::array<std::string_view, 7> kNames = {
    "white", "black", "crosshair", "grid", "checkerboard", "grey_ramp", "projector_number"};
const cv::Scalar kWhite(255, 255, 255);

}  // namespace

std::span<const std::string_view> testPatternNames() {
  return kNames;
}

std::string_view testPatternName(TestPattern pattern) {
  return kNames[static_cast<std::size_t>(pattern)];
}

std::expected<TestPattern, std::string> parseTestPattern(std::string_view text) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == text) return static_cast<TestPattern>(i);
  std::string all;
  for (auto n : kNames) all += (all.empty() ? "" : ", ") + std::string(n);
  return std::unexpected("test pattern: value '" + std::string(text) + "': expected one of " + all);
}

cv::Mat makeTestPattern(TestPattern pattern, cv::Size size, int projector,
                        const TestPatternOptions& o) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(0, 0, 0));
  const int w = size.width, h = size.height;
  const int step = std::max(o.grid_px, 1), line = std::max(o.line_px, 1);
  switch (pattern) {
    case TestPattern::White:
      img.setTo(kWhite);
      break;
    case TestPattern::Black:
      break;
    case TestPattern::Crosshair:
      // Centre lines through the principal point's nominal position and a border: shows the
      // image's middle and its edges on the wall.
      cv::rectangle(img, {0, (h - line) / 2, w, line}, kWhite, cv::FILLED);
      cv::rectangle(img, {(w - line) / 2, 0, line, h}, kWhite, cv::FILLED);
      cv::rectangle(img, {0, 0, w, h}, kWhite, line);
      break;
    case TestPattern::Grid:
      for (int x = 0; x < w; x += step) cv::rectangle(img, {x, 0, line, h}, kWhite, cv::FILLED);
      for (int y = 0; y < h; y += step) cv::rectangle(img, {0, y, w, line}, kWhite, cv::FILLED);
      cv::rectangle(img, {w - line, 0, line, h}, kWhite, cv::FILLED);
      cv::rectangle(img, {0, h - line, w, line}, kWhite, cv::FILLED);
      break;
    case TestPattern::Checkerboard:
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (((x / step) + (y / step)) % 2 == 0) img.at<cv::Vec3b>(y, x) = {255, 255, 255};
      break;
    case TestPattern::GreyRamp:
      // Drive levels are linear light, so equal steps are equal steps of light.
      for (int x = 0; x < w; ++x) {
        const double f = w > 1 ? static_cast<double>(x) / (w - 1) : 0.0;
        const double q =
            o.ramp_steps > 1
                ? std::min(std::floor(f * o.ramp_steps), o.ramp_steps - 1.0) / (o.ramp_steps - 1)
                : f;
        img.col(x).setTo(cv::Scalar::all(std::round(255.0 * q)));
      }
      break;
    case TestPattern::ProjectorNumber: {
      const std::string text = std::to_string(projector + 1);
      const double scale = h / 60.0;  // digits about half the image's height
      const int thick = std::max(2, h / 40);
      int base = 0;
      const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thick, &base);
      cv::putText(img, text, {(w - ts.width) / 2, (h + ts.height) / 2}, cv::FONT_HERSHEY_SIMPLEX,
                  scale, kWhite, thick, cv::LINE_AA);
      cv::rectangle(img, {0, 0, w, h}, kWhite, std::max(line, h / 60));
      break;
    }
  }
  return img;
}

}  // namespace procam::unit
