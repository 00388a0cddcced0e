#include "firmware_host/display/display_frame_source.hpp"

#include <algorithm>
#include <chrono>

#include "firmware_host/display/display_gl_thread.hpp"
#include "sched/simulated_clock.hpp"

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
  const auto eye = static_cast<std::size_t>(display_->eyeOf(frame));
  if (asynchronous()) adoptFinishedDrawing(options_.async.clock->now());
  Drawn& drawn = drives_[eye];
  enum class Why { Current, Changed, Cadence, Moved } why = Why::Current;
  if (drawn.frame < 0 || frame < drawn.frame ||
      (asynchronous() && drawn_generation_[eye] != generation_))
    why = Why::Changed;
  else if (frame - drawn.frame >= options_.render_every)
    why = Why::Cadence;
  else if (options_.rerender_move_mm > 0 &&
           (cv::norm(gaze->head_mm - drawn.gaze.head_mm) >= options_.rerender_move_mm ||
            cv::norm(gaze->target_mm - drawn.gaze.target_mm) >= options_.rerender_move_mm))
    why = Why::Moved;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool draw = why != Why::Current && !(asynchronous() && in_flight_);
  if (draw) {
    ++counts_.renders;
    ++(why == Why::Changed   ? counts_.renders_changed
       : why == Why::Cadence ? counts_.renders_cadence
                             : counts_.renders_moved);
  }
  if (draw && asynchronous()) {
    postDrawing(*gaze, frame);
  } else if (draw) {
    sched::WallChargedScope gpu;  // the GL calls up to the read-back's fence
    auto d = display_->renderDrives(*gaze, frame);
    if (!d) {
      error_ = d.error();
      drawn = {};
      return false;
    }
    drawn = {frame, *gaze, std::move(d->drive)};
  }
  const auto t1 = Clock::now();
  counts_.render_s += std::chrono::duration<double>(t1 - t0).count();
  if (drawn.frame < 0) {  // asynchronous: the first drawing is still being made
    ++counts_.before_first_drawing;
    words_.clear();
    return true;
  }
  std::vector<cv::Mat> words = freeWordSet();
  auto w = display_->packWordsInto(drawn.drive, frame, words);
  counts_.pack_s += std::chrono::duration<double>(Clock::now() - t1).count();
  if (!w) {
    error_ = w.error();
    return false;
  }
  words_ = std::move(words);
  ++counts_.packs;
  if (asynchronous() && last_packed_drawing_[eye] != drawn.frame) {
    last_packed_drawing_[eye] = drawn.frame;
    counts_.redraw_latency_frames.push_back(frame - drawn.frame);
  }
  return true;
}

namespace {

// Whether this header is the only holder of its buffer (the others release theirs on other
// threads: the reference count is read as they write it, atomically).
bool onlyHolder(const cv::Mat& m) {
  return m.u != nullptr && __atomic_load_n(&m.u->refcount, __ATOMIC_ACQUIRE) == 1;
}

}  // namespace

std::vector<cv::Mat> DisplayFrameSource::freeWordSet() {
  for (auto& set : word_sets_)
    if (std::all_of(set.begin(), set.end(), onlyHolder)) return set;  // headers: shared buffers
  return {};  // every set is still out: fresh buffers this frame
}

void DisplayFrameSource::invalidate() {
  if (!asynchronous()) {
    drives_ = {};
    return;
  }
  ++generation_;  // the drawings there are stay on show until new ones are finished
}

void DisplayFrameSource::adoptFinishedDrawing(sched::TimePoint now) {
  std::lock_guard lock(async_mu_);
  if (!async_error_.empty()) return;
  if (!finished_.value || !finished_.readyBy(now)) return;
  Finished& f = *finished_.value;
  const auto eye = static_cast<std::size_t>(display_->eyeOf(f.drawn.frame));
  drives_[eye] = std::move(f.drawn);
  drawn_generation_[eye] = f.generation;
  finished_ = {};
  in_flight_ = false;
}

void DisplayFrameSource::postDrawing(const Gaze& gaze, std::int64_t frame) {
  in_flight_ = true;
  // The pipeline is the one of now: setDisplay's caller finishes the lane's work before it
  // replaces it.
  options_.async.lane->post([this, gaze, frame, generation = generation_, display = display_] {
    Stamped<std::optional<Finished>> result;
    const auto t0 = std::chrono::steady_clock::now();
    auto drawn = runGpuWork(
        *options_.async.gl, *options_.async.gl_mutex, [&]() -> std::expected<void, std::string> {
          auto d = display->renderDrives(gaze, frame);
          if (!d) return std::unexpected(d.error());
          result.value = Finished{{frame, gaze, std::move(d->drive)}, generation};
          return {};
        });
    result.ready_at = options_.async.clock->now();  // the end of the drawing, in unit time
    std::lock_guard lock(async_mu_);
    counts_.render_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!drawn && async_error_.empty())
      async_error_ = "display frame source: drawing lane: " + drawn.error();
    finished_ = std::move(result);
  });
}

std::expected<void, std::string> DisplayFrameSource::changeDisplay(
    std::function<std::expected<void, std::string>(DisplayPipeline&)> change) {
  if (!asynchronous()) {
    sched::WallChargedScope gpu;
    auto r = change(*display_);
    invalidate();
    return r;
  }
  options_.async.lane->post([this, change = std::move(change), display = display_] {
    auto changed =
        runGpuWork(*options_.async.gl, *options_.async.gl_mutex, [&] { return change(*display); });
    if (changed) return;
    std::lock_guard lock(async_mu_);
    if (async_error_.empty())
      async_error_ = "display frame source: drawing lane: " + changed.error();
  });
  invalidate();
  return {};
}

std::expected<void, std::string> DisplayFrameSource::prime(std::int64_t frame,
                                                           sched::TimePoint start) {
  const auto gaze = gaze_(start);
  if (!gaze)
    return std::unexpected("display frame source: no viewer position for frame " +
                           std::to_string(frame));
  auto d = display_->renderDrives(*gaze, frame);
  if (!d) return std::unexpected(d.error());
  const auto eye = static_cast<std::size_t>(display_->eyeOf(frame));
  drives_[eye] = {frame, *gaze, std::move(d->drive)};
  drawn_generation_[eye] = generation_;
  while (word_sets_.size() < kWordSets) {
    std::vector<cv::Mat> set(static_cast<std::size_t>(display_->projectorCount()));
    for (int j = 0; j < display_->projectorCount(); ++j)
      set[static_cast<std::size_t>(j)] = cv::Mat::zeros(display_->projectorSize(j), CV_32SC1);
    word_sets_.push_back(std::move(set));
  }
  ++counts_.renders;
  ++counts_.renders_changed;
  return {};
}

std::optional<DisplayFrameSource::Shown> DisplayFrameSource::lastPacked(int eye) const {
  if (eye < 0 || eye >= static_cast<int>(drives_.size())) return std::nullopt;
  const Drawn& d = drives_[static_cast<std::size_t>(eye)];
  if (d.frame < 0 || d.drive.empty()) return std::nullopt;
  return Shown{d.frame, d.gaze, &d.drive};
}

DisplayFrameSource::Counts DisplayFrameSource::counts() const {
  std::lock_guard lock(async_mu_);
  return counts_;
}

void DisplayFrameSource::finishDrawing() {
  if (asynchronous()) options_.async.lane->drain();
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
  if (asynchronous()) {
    std::lock_guard lock(async_mu_);
    if (!async_error_.empty()) return std::unexpected(async_error_);
  }
  // The inline side's frame is not this one any more: a later operator() makes its own.
  frame_ = -1;
  words_.clear();
  if (!makeFrame(r.frame, r.start)) return std::unexpected(error_);
  if (words_.empty()) return {};  // nothing drawn yet: the projectors repeat their frame
  auto published = out.publish(r.frame, std::move(words_));
  words_.clear();
  return published;
}

}  // namespace procam::unit
