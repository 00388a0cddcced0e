#include "firmware_host/console/test_patterns.hpp"

#include <algorithm>
#include <array>

#include <opencv2/imgproc.hpp>

namespace procam::console {
namespace {

constexpr std::array<std::string_view, 7> kNames = {
    "white", "black", "crosshair", "grid", "checkerboard", "grey_ramp", "number"};

std::string nameList() {
  std::string s;
  for (auto n : kNames) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

}  // namespace

std::span<const std::string_view> testPatternNames() {
  return kNames;
}

bool isTestPattern(std::string_view name) {
  return std::find(kNames.begin(), kNames.end(), name) != kNames.end();
}

std::expected<cv::Mat, std::string> makeTestPattern(std::string_view name, cv::Size size,
                                                    int projector) {
  if (size.width < 16 || size.height < 16)
    return std::unexpected("test pattern '" + std::string(name) + "': projector size " +
                           std::to_string(size.width) + "x" + std::to_string(size.height) +
                           ": expected at least 16x16");
  cv::Mat img(size, CV_8UC1, cv::Scalar(0));
  const int w = size.width, h = size.height;
  const int cell = std::max(1, w / 16);
  if (name == "white") {
    img.setTo(255);
  } else if (name == "black") {
    // already dark
  } else if (name == "crosshair") {
    cv::line(img, {w / 2, 0}, {w / 2, h - 1}, 255, 3);
    cv::line(img, {0, h / 2}, {w - 1, h / 2}, 255, 3);
    cv::rectangle(img, {0, 0}, {w - 1, h - 1}, 255, 3);
  } else if (name == "grid") {
    for (int x = 0; x < w; x += cell) cv::line(img, {x, 0}, {x, h - 1}, 255, 1);
    for (int y = 0; y < h; y += cell) cv::line(img, {0, y}, {w - 1, y}, 255, 1);
    cv::line(img, {w - 1, 0}, {w - 1, h - 1}, 255, 1);
    cv::line(img, {0, h - 1}, {w - 1, h - 1}, 255, 1);
  } else if (name == "checkerboard") {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (((x / cell) + (y / cell)) % 2 == 0) img.at<std::uint8_t>(y, x) = 255;
  } else if (name == "grey_ramp") {
    for (int x = 0; x < w; ++x)
      img.col(x).setTo(static_cast<int>((255LL * x + (w - 1) / 2) / std::max(1, w - 1)));
  } else if (name == "number") {
    const std::string text = std::to_string(projector + 1);
    const double scale = h / 60.0;
    const int thickness = std::max(2, h / 40);
    int baseline = 0;
    const cv::Size t = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    cv::putText(img, text, {(w - t.width) / 2, (h + t.height) / 2}, cv::FONT_HERSHEY_SIMPLEX, scale,
                255, thickness, cv::LINE_AA);
  } else {
    return std::unexpected("test pattern '" + std::string(name) + "': expected one of " +
                           nameList());
  }
  return img;
}

}  // namespace procam::console
