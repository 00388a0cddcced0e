#include "firmware_host/console/model_pictures.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace procam::console {

std::expected<void, std::string> publishModelPictures(PictureStore& store,
                                                      const hw::UnitDescription& desc,
                                                      std::span<const unit::CodeMaps> maps,
                                                      const unit::SurfaceModel& model) {
  for (int c = 0; c < static_cast<int>(desc.cameras.size()); ++c) {
    cv::Mat cols;
    for (const auto& m : maps) {
      if (m.camera != c) continue;
      if (cols.empty()) {
        cols = m.col.clone();
        continue;
      }
      for (int y = 0; y < cols.rows; ++y)
        for (int x = 0; x < cols.cols; ++x)
          if (std::isnan(cols.at<float>(y, x))) cols.at<float>(y, x) = m.col.at<float>(y, x);
    }
    if (!cols.empty())
      if (auto p = store.publish(ImageKind::ColumnMap, c, cols); !p) return p;
    const cv::Mat& pts = model.cameraPoints(c);
    if (!pts.empty()) {
      std::vector<cv::Mat> xyz;
      cv::split(pts, xyz);
      if (cv::countNonZero(xyz[2] == xyz[2]) > 0)
        if (auto p = store.publish(ImageKind::Depth, c, xyz[2]); !p) return p;
    }
  }
  for (int j = 0; j < static_cast<int>(desc.projectors.size()); ++j) {
    const cv::Size size(desc.projectors[static_cast<std::size_t>(j)].width,
                        desc.projectors[static_cast<std::size_t>(j)].height);
    cv::Mat cover(size, CV_8UC1, cv::Scalar(0));
    bool any = false;
    for (const auto& m : maps) {
      if (m.projector != j || m.row.empty()) continue;
      any = true;
      for (int y = 0; y < m.col.rows; ++y)
        for (int x = 0; x < m.col.cols; ++x) {
          const float u = m.col.at<float>(y, x), v = m.row.at<float>(y, x);
          if (std::isnan(u) || std::isnan(v)) continue;
          const int px = static_cast<int>(std::lround(u)), py = static_cast<int>(std::lround(v));
          if (px >= 0 && py >= 0 && px < size.width && py < size.height)
            cover.at<std::uint8_t>(py, px) = 255;
        }
    }
    if (!any) continue;
    cv::morphologyEx(cover, cover, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
    if (auto p = store.publish(ImageKind::Coverage, j, cover); !p) return p;
  }
  return {};
}

std::vector<unit::CodeMaps> modelMaps(const unit::SurfaceModel& model) {
  std::vector<unit::CodeMaps> maps;
  const auto& cal = model.calibration();
  for (int c = 0; c < static_cast<int>(cal.cameras.size()); ++c)
    for (int j = 0; j < static_cast<int>(cal.projectors.size()); ++j)
      if (const unit::CodeMaps* m = model.maps(c, j)) maps.push_back(*m);
  return maps;
}

}  // namespace procam::console
