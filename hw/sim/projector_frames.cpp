#include "hw/sim/projector_frames.hpp"

namespace procam::hw::sim {

std::uint32_t packedWord32(const cv::Mat& frame, int x, int y) {
  return static_cast<std::uint32_t>(frame.ptr<std::int32_t>(y)[x]);
}

std::expected<cv::Mat, std::string> packPlanes(std::span<const cv::Mat> planes) {
  if (planes.empty() || planes.size() > 32)
    return std::unexpected("packPlanes: " + std::to_string(planes.size()) +
                           " planes: expected 1 to 32");
  const cv::Size size = planes[0].size();
  cv::Mat out(size, CV_32SC1, cv::Scalar(0));
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const cv::Mat& p = planes[k];
    if (p.empty()) continue;  // an empty plane is dark
    if (p.type() != CV_8UC1 || p.size() != size)
      return std::unexpected("packPlanes: plane " + std::to_string(k) +
                             ": expected CV_8UC1 of the first plane's size");
    const std::uint32_t bit = 1u << k;
    for (int y = 0; y < size.height; ++y) {
      const std::uint8_t* src = p.ptr<std::uint8_t>(y);
      auto* dst = out.ptr<std::uint32_t>(y);
      for (int x = 0; x < size.width; ++x)
        if (src[x]) dst[x] |= bit;
    }
  }
  return out;
}

DisplayedFrames::DisplayedFrames(cv::Size size, PlaneWordFn word, int history)
    : size_(size), word_(word), history_(static_cast<std::size_t>(std::max(history, 2))) {}

std::expected<void, std::string> DisplayedFrames::show(std::int64_t frame, const cv::Mat& packed) {
  if (packed.size() != size_)
    return std::unexpected("projector frame " + std::to_string(frame) + ": size " +
                           std::to_string(packed.cols) + "x" + std::to_string(packed.rows) +
                           ": expected " + std::to_string(size_.width) + "x" +
                           std::to_string(size_.height));
  cv::Mat words;
  if (word_ == packedWord32) {
    if (packed.type() != CV_32SC1)
      return std::unexpected("projector frame " + std::to_string(frame) +
                             ": expected CV_32SC1 (bit k = slot k)");
    words = packed.clone();  // the caller may reuse its buffer for the next frame
  } else {
    words.create(size_, CV_32SC1);
    for (int y = 0; y < size_.height; ++y) {
      auto* dst = words.ptr<std::uint32_t>(y);
      for (int x = 0; x < size_.width; ++x) dst[x] = word_(packed, x, y);
    }
  }
  while (!entries_.empty() && entries_.back().frame >= frame) entries_.pop_back();
  entries_.push_back({frame, std::move(words)});
  while (entries_.size() > history_) entries_.pop_front();
  return {};
}

const cv::Mat& DisplayedFrames::wordsFor(std::int64_t frame) const {
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it)
    if (it->frame <= frame) return it->words;
  return dark_;
}

}  // namespace procam::hw::sim
