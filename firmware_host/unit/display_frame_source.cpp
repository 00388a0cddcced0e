#include "firmware_host/unit/display_frame_source.hpp"

#include <algorithm>
#include <chrono>

namespace procam::unit {

DisplayFrameSource::DisplayFrameSource(DisplayPipeline& display, GazeAt gaze,
                                       FrameSourceOptions options)
    : display_(&display), gaze_(std::move(gaze)), options_(options) {
  options_.render_every = std::max<std::int64_t>(1, options_.render_every);
}

bool DisplayFrameSource::makeFrame(const FrameRequest& r) {
  const auto gaze = gaze_(r.start);
  if (!gaze) {
    error_ = "display frame source: no viewer position for frame " + std::to_string(r.frame);
    return false;
  }
  Drawn& drawn = drives_[static_cast<std::size_t>(display_->eyeOf(r.frame))];
  enum class Why { Current, Changed, Cadence, Moved } why = Why::Current;
  if (drawn.frame < 0 || r.frame < drawn.frame)
    why = Why::Changed;
  else if (r.frame - drawn.frame >= options_.render_every)
    why = Why::Cadence;
  else if (options_.rerender_move_mm > 0 &&
           (cv::norm(gaze->head_mm - drawn.gaze.head_mm) >= options_.rerender_move_mm ||
            cv::norm(gaze->target_mm - drawn.gaze.target_mm) >= options_.rerender_move_mm))
    why = Why::Moved;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (why != Why::Current) {
    auto d = display_->renderDrives(*gaze, r.frame);
    if (!d) {
      error_ = d.error();
      drawn = {};
      return false;
    }
    drawn = {r.frame, *gaze, std::move(d->drive)};
    ++counts_.renders;
    ++(why == Why::Changed   ? counts_.renders_changed
       : why == Why::Cadence ? counts_.renders_cadence
                             : counts_.renders_moved);
  }
  const auto t1 = Clock::now();
  counts_.render_s += std::chrono::duration<double>(t1 - t0).count();
  auto w = display_->packWords(drawn.drive, r.frame);
  counts_.pack_s += std::chrono::duration<double>(Clock::now() - t1).count();
  if (!w) {
    error_ = w.error();
    return false;
  }
  words_ = std::move(*w);
  ++counts_.packs;
  return true;
}

cv::Mat DisplayFrameSource::operator()(const FrameRequest& r) {
  if (r.projector < 0 || r.projector >= display_->projectorCount()) {
    error_ = "display frame source: projector " + std::to_string(r.projector) + ", expected 0.." +
             std::to_string(display_->projectorCount() - 1);
    return {};
  }
  if (r.slots != nullptr &&
      *r.slots !=
          display_->plan().frame(r.frame).projectors[static_cast<std::size_t>(r.projector)]) {
    error_ = "display frame source: frame " + std::to_string(r.frame) + " projector " +
             std::to_string(r.projector) +
             ": the unit's slots differ from the display's plan, expected the same plan";
    return {};
  }
  if (r.frame != frame_) {
    frame_ = r.frame;
    words_.clear();
    if (!makeFrame(r)) return {};
  }
  if (words_.empty()) return {};  // this frame failed
  return words_[static_cast<std::size_t>(r.projector)];
}

}  // namespace procam::unit
