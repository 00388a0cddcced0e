#pragma once
// What each simulated projector shows: its packed video frames, by frame number. A packed frame
// holds all of a frame's binary planes, bit k of a pixel's 24-bit word = slot k's plane
// (DESIGN.md). How the word sits in the video pixel is the renderer's business
// (render/plane_order.hpp); hw/sim may not include render, so reading a frame goes through a
// PlaneWordFn the caller can swap for one that knows the renderer's byte order.
#include <cstdint>
#include <deque>
#include <expected>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace procam::hw::sim {

// The slot word (bit k = slot k) of pixel (x, y) of a packed frame.
using PlaneWordFn = std::uint32_t (*)(const cv::Mat& frame, int x, int y);

// The simulation's own packing: CV_32SC1, the word itself.
std::uint32_t packedWord32(const cv::Mat& frame, int x, int y);
// planes[k] (CV_8UC1, non-zero = lit) -> CV_32SC1 with bit k = planes[k]; at most 32 planes, all
// of one size. For tests and for callers that hold planes rather than a packed frame.
std::expected<cv::Mat, std::string> packPlanes(std::span<const cv::Mat> planes);

class DisplayedFrames {
 public:
  explicit DisplayedFrames(cv::Size size, PlaneWordFn word = packedWord32, int history = 4);

  // From `frame` on, the projector shows `packed` (until a later show). Like a DLP fed over its
  // video port it repeats the last frame it received when none arrives. Frames are kept unpacked
  // as words (CV_32SC1); a show for an earlier frame than one already given replaces the later.
  std::expected<void, std::string> show(std::int64_t frame, const cv::Mat& packed);
  // The words shown during `frame` (CV_32SC1), or an empty Mat before anything was shown (dark).
  const cv::Mat& wordsFor(std::int64_t frame) const;
  cv::Size size() const { return size_; }

 private:
  struct Entry {
    std::int64_t frame;
    cv::Mat words;
  };
  cv::Size size_;
  PlaneWordFn word_;
  std::size_t history_;
  std::deque<Entry> entries_;
  cv::Mat dark_;
};

}  // namespace procam::hw::sim
