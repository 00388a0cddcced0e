#include "vision/image_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include "vision/input_file.hpp"
#include "vision/input_limits.hpp"

namespace procam::vision {

std::string imageSizeProblem(const std::string& name, int width, int height) {
  if (width <= kMaxImageSide && height <= kMaxImageSide &&
      std::int64_t{width} * height <= kMaxImagePixels)
    return {};
  return name + ": image " + std::to_string(width) + "x" + std::to_string(height) +
         ": expected at most " + std::to_string(kMaxImageSide) + " pixels a side and " +
         std::to_string(kMaxImagePixels) + " in all";
}

std::expected<cv::Mat, std::string> readImageFile(const std::filesystem::path& path, int flags) {
  auto bytes = readInputFile(path, InputKind::kImage);
  if (!bytes) return std::unexpected(bytes.error());
  cv::Mat image;
  if (bytes->empty()) return image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes->size()), CV_8U, bytes->data()), flags);
  } catch (const cv::Exception&) {
    image.release();  // undecodable: the caller's message says what it wanted
  }
  if (auto problem = imageSizeProblem(path.string(), image.cols, image.rows); !problem.empty())
    return std::unexpected(problem);
  return image;
}

}  // namespace procam::vision
