#pragma once
// The console's pictures and calibration figures, published by the unit's pipeline tasks (worker
// threads: capture, decode, model, render, calibration) and read by the HTTP threads. Each
// picture is encoded to PNG once, when published, so a browser refreshing every few seconds costs
// the unit nothing but a copy under this store's own mutex.
#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/console/console_backend.hpp"

namespace procam::console {

class PictureStore {
 public:
  // 8-bit or 16-bit grey, or BGR: shown as it is. CV_32FC1 (columns, depth; NaN = invalid): in
  // false colour over the map's own range. Errors name the kind, index and the image type.
  std::expected<void, std::string> publish(ImageKind kind, int index, const cv::Mat& image);
  std::optional<std::string> png(ImageKind kind, int index) const;
  void setResiduals(std::vector<ResidualView> views);
  std::vector<ResidualView> residuals() const;

 private:
  mutable std::mutex mu_;
  // Shared, so a reader copies the bytes after the lock and a publisher frees the old ones after
  // it: neither holds the lock for a copy (the HTTP threads run at a low priority).
  std::map<std::pair<ImageKind, int>, std::shared_ptr<const std::string>> png_;
  std::vector<ResidualView> residuals_;
};

}  // namespace procam::console
