#include "firmware_host/console/images.hpp"

#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace procam::console {

std::optional<std::string> encodePng(const cv::Mat& image) {
  if (image.empty()) return std::nullopt;
  cv::Mat img = image;
  if (img.type() == CV_16UC1) img.convertTo(img, CV_8UC1, 1.0 / 257.0);
  if (img.type() != CV_8UC1 && img.type() != CV_8UC3) return std::nullopt;
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(".png", img, bytes)) return std::nullopt;
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat falseColour(const cv::Mat& map, double lo, double hi) {
  CV_Assert(map.type() == CV_32FC1);
  cv::Mat valid = (map == map);  // false for NaN
  if (lo >= hi) {
    double mn = 0, mx = 0;
    if (cv::countNonZero(valid) > 0) cv::minMaxLoc(map, &mn, &mx, nullptr, nullptr, valid);
    lo = mn;
    hi = mx > mn ? mx : mn + 1;
  }
  cv::Mat grey;
  map.convertTo(grey, CV_8UC1, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), ~valid);
  return colour;
}

}  // namespace procam::console
