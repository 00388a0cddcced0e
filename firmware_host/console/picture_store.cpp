#include "firmware_host/console/picture_store.hpp"

#include "firmware_host/console/images.hpp"

namespace procam::console {

std::expected<void, std::string> PictureStore::publish(ImageKind kind, int index,
                                                       const cv::Mat& image) {
  const std::string what =
      "picture " + std::string(imageKindName(kind)) + " " + std::to_string(index);
  if (index < 0) return std::unexpected(what + ": index: expected 0 or more");
  const cv::Mat shown = image.type() == CV_32FC1 ? falseColour(image) : image;
  auto bytes = encodePng(shown);
  if (!bytes)
    return std::unexpected(what + ": image of type " + cv::typeToString(image.type()) + " " +
                           std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           ": expected a non-empty CV_8UC1, CV_16UC1, CV_8UC3 or CV_32FC1");
  auto shared = std::make_shared<const std::string>(std::move(*bytes));
  {
    std::lock_guard lock(mu_);
    png_[{kind, index}].swap(shared);
  }
  return {};  // the previous picture, if any, is freed here
}

std::optional<std::string> PictureStore::png(ImageKind kind, int index) const {
  std::shared_ptr<const std::string> bytes;
  {
    std::lock_guard lock(mu_);
    auto it = png_.find({kind, index});
    if (it == png_.end()) return std::nullopt;
    bytes = it->second;
  }
  return *bytes;
}

void PictureStore::setResiduals(std::vector<ResidualView> views) {
  std::lock_guard lock(mu_);
  residuals_ = std::move(views);
}

std::vector<ResidualView> PictureStore::residuals() const {
  std::lock_guard lock(mu_);
  return residuals_;
}

}  // namespace procam::console
