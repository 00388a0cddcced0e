#include "vision/model_io.hpp"

#include <opencv2/imgcodecs.hpp>

#include "vision/atomic_file.hpp"
#include "vision/image_file.hpp"
#include "vision/ply_io.hpp"

namespace procam::vision {

std::expected<cv::Mat, std::string> readPointMap(const std::filesystem::path& path) {
  const std::string where = path.string();
  try {
    auto read = readImageFile(path, cv::IMREAD_UNCHANGED);
    if (!read) return std::unexpected(read.error());
    const cv::Mat m = std::move(*read);
    if (m.empty()) return std::unexpected(where + ": not an image OpenCV can read");
    if (m.type() != CV_32FC3)
      return std::unexpected(where + ": holds " + std::to_string(m.channels()) + " channel(s) of " +
                             (m.depth() == CV_32F ? "float" : "integer") +
                             ", expected a point map (3 channels of 32-bit float X Y Z)");
    return m;
  } catch (const cv::Exception&) {
    return std::unexpected(where +
                           ": cannot decode, expected a point map (3 channels of 32-bit "
                           "float X Y Z)");
  }
}

std::expected<void, std::string> writeImageAtomically(const std::filesystem::path& path,
                                                      const cv::Mat& image) {
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(path.extension().string(), image, bytes))
      return std::unexpected(path.string() + ": cannot encode an image of this kind");
  } catch (const cv::Exception&) {
    return std::unexpected(path.string() + ": cannot encode, expected an image type the " +
                           path.extension().string() + " format holds");
  }
  return writeBytesAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace procam::vision
