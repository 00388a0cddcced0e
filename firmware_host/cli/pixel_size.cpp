#include "firmware_host/cli/pixel_size.hpp"

#include "vision/code_pattern.hpp"

namespace procam::cli {

ValueParser<cv::Size> pixelSize() {
  return
      [](const std::string& opt, const std::string& text) { return vision::parseSize(opt, text); };
}

ValueParser<cv::Size> pixelSize(int lo, int hi, std::string expected) {
  return [lo, hi, expected](const std::string& opt,
                            const std::string& text) -> std::expected<cv::Size, std::string> {
    const auto size = vision::parseSize(opt, text);
    if (!size || size->width < lo || size->height < lo || size->width > hi || size->height > hi)
      return std::unexpected(badValue(opt, text, expected));
    return *size;
  };
}

}  // namespace procam::cli
