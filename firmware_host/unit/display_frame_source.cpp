#include "firmware_host/unit/display_frame_source.hpp"

#include "firmware_host/unit/display_packing.hpp"

namespace procam::unit {

cv::Mat DisplayFrameSource::operator()(const FrameRequest& r) {
  if (r.projector < 0 || r.projector >= display_.projectorCount()) {
    error_ = "display frame source: projector " + std::to_string(r.projector) + ", expected 0.." +
             std::to_string(display_.projectorCount() - 1);
    return {};
  }
  if (r.slots != nullptr &&
      *r.slots !=
          display_.plan().frame(r.frame).projectors[static_cast<std::size_t>(r.projector)]) {
    error_ = "display frame source: frame " + std::to_string(r.frame) + " projector " +
             std::to_string(r.projector) +
             ": the unit's slots differ from the display's plan, expected the same plan";
    return {};
  }
  if (r.frame != frame_) {
    frame_ = r.frame;
    words_.clear();
    auto f = display_.renderFrame(gaze_(r.start), r.frame);
    if (!f) {
      error_ = f.error();
      return {};
    }
    ++renders_;
    for (const auto& packed : f->packed) words_.push_back(rendererFrameWords(packed));
  }
  if (words_.empty()) return {};  // this frame's render failed
  return words_[static_cast<std::size_t>(r.projector)];
}

}  // namespace procam::unit
