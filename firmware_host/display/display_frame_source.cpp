#include "firmware_host/display/display_frame_source.hpp"

#include <algorithm>
#include <chrono>

namespace procam::unit {

DisplayFrameSource::DisplayFrameSource(DisplayPipeline& display, GazeAt gaze,
                                       FrameSourceOptions options)
    : display_(&display), gaze_(std::move(gaze)), options_(options) {
  options_.render_every = std::max<std::int64_t>(1, options_.render_every);
}

bool DisplayFrameSource::makeFrame(std::int64_t frame, sched::TimePoint start) {
  const auto gaze = gaze_(start);
  if (!gaze) {
    error_ = "display frame source: no viewer position for frame " + std::to_string(frame);
    return false;
  }
  Drawn& drawn = drives_[static_cast<std::size_t>(display_->eyeOf(frame))];
  enum class Why { Current, Changed, Cadence, Moved } why = Why::Current;
  if (drawn.frame < 0 || frame < drawn.frame)
    why = Why::Changed;
  else if (frame - drawn.frame >= options_.render_every)
    why = Why::Cadence;
  else if (options_.rerender_move_mm > 0 &&
           (cv::norm(gaze->head_mm - drawn.gaze.head_mm) >= options_.rerender_move_mm ||
            cv::norm(gaze->target_mm - drawn.gaze.target_mm) >= options_.rerender_move_mm))
    why = Why::Moved;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (why != Why::Current) {
    auto d = display_->renderDrives(*gaze, frame);
    if (!d) {
      error_ = d.error();
      drawn = {};
      return false;
    }
    drawn = {frame, *gaze, std::move(d->drive)};
    ++counts_.renders;
    ++(why == Why::Changed   ? counts_.renders_changed
       : why == Why::Cadence ? counts_.renders_cadence
                             : counts_.renders_moved);
  }
  const auto t1 = Clock::now();
  counts_.render_s += std::chrono::duration<double>(t1 - t0).count();
  auto w = display_->packWords(drawn.drive, frame);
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
    if (!makeFrame(r.frame, r.start)) return {};
  }
  if (words_.empty()) return {};  // this frame failed
  return words_[static_cast<std::size_t>(r.projector)];
}

std::expected<void, std::string> DisplayFrameSource::render(const RenderRequest& r,
                                                            DisplayFrameHandoff& out) {
  if (out.projectors() != display_->projectorCount())
    return std::unexpected("display frame source: a hand-off of " +
                           std::to_string(out.projectors()) + " projectors, expected " +
                           std::to_string(display_->projectorCount()));
  if (r.slots != nullptr && r.slots->projectors != display_->plan().frame(r.frame).projectors)
    return std::unexpected("display frame source: frame " + std::to_string(r.frame) +
                           ": the unit's slots differ from the display's plan, expected the "
                           "same plan");
  // The inline side's frame is not this one any more: a later operator() makes its own.
  frame_ = -1;
  words_.clear();
  if (!makeFrame(r.frame, r.start)) return std::unexpected(error_);
  auto published = out.publish(r.frame, std::move(words_));
  words_.clear();
  return published;
}

}  // namespace procam::unit
