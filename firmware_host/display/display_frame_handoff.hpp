#pragma once
// The render task's finished frames, handed to the present task (DESIGN.md, "One frame": the
// renderer makes the next frame; if it is late the last packed frame is shown again, the display
// never stalls). One writer, the render task on the worker thread, publishes every projector's
// slot words of a frame; per projector one reader (the SimUnit's present task on the real-time
// thread, or that projector's scanout thread in the hardware unit) takes the words of exactly
// the frame it presents: a frame made for another frame carries that frame's code planes, so it
// is never shown instead (the reader gets nothing and the projector repeats, counted).
//
// Per projector a ring of kDepth slots, each an atomic state and the words. The state is the
// frame published there, kEmpty, kWriting (the writer owns the words) or pinned(frame) (the
// reader is copying the words' header). A side touches the words only after a compare-exchange
// gave them to it, so the two never access one cv::Mat at the same time, and neither ever waits:
// the reader finding its frame pinned away or absent returns an empty Mat; the writer finding a
// slot pinned takes another (one reader pins at most one slot at a time, for a header copy).
// Taking copies a cv::Mat header (an atomic reference count, no allocation); the hand-off keeps
// its reference until the writer reuses the slot, so the buffers are freed on the writer's side.
#include <array>
#include <atomic>
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/unit_types.hpp"

namespace procam::unit {

class DisplayFrameHandoff {
 public:
  // Frames kept per projector: the one presented next, the one after it (the render task works
  // a frame ahead), one being written, one a late reader may still hold pinned.
  static constexpr int kDepth = 4;

  explicit DisplayFrameHandoff(int projectors);
  DisplayFrameHandoff(const DisplayFrameHandoff&) = delete;
  DisplayFrameHandoff& operator=(const DisplayFrameHandoff&) = delete;

  int projectors() const { return static_cast<int>(rings_.size()); }

  // Writer (one thread): every projector's words of `frame` (one Mat per projector; an empty Mat
  // publishes nothing for that projector). The oldest frame of each ring gives way. Fails, naming
  // the count, when `words` is not one per projector.
  std::expected<void, std::string> publish(std::int64_t frame, std::vector<cv::Mat> words);

  // Reader of `projector` (one thread per projector): the words of `frame` when published, else
  // an empty Mat (counted as missing). Never waits, never allocates.
  cv::Mat take(int projector, std::int64_t frame);
  // take() as the unit's frame source.
  FrameSource frameSource() {
    return [this](const FrameRequest& r) { return take(r.projector, r.frame); };
  }

  struct Counts {
    std::uint64_t published = 0;  // frames published (all projectors at once)
    std::uint64_t taken = 0;      // projector frames handed out
    std::uint64_t missing = 0;    // asked for and not there (not rendered in time, or refused)
    std::int64_t newest = -1;     // the newest frame published, -1: none yet
  };
  Counts counts() const;

 private:
  static constexpr std::int64_t kEmpty = -1;
  static constexpr std::int64_t kWriting = -2;
  // pinned(f) = -3 - f: below every other state, and it still names the frame.
  static constexpr std::int64_t pinned(std::int64_t frame) { return -3 - frame; }

  struct Slot {
    std::atomic<std::int64_t> state{kEmpty};
    cv::Mat words;
  };
  using Ring = std::array<Slot, kDepth>;
  bool publishOne(Ring& ring, std::int64_t frame, cv::Mat words);

  std::vector<std::unique_ptr<Ring>> rings_;
  std::atomic<std::uint64_t> published_{0}, taken_{0}, missing_{0};
  std::atomic<std::int64_t> newest_{-1};
};

}  // namespace procam::unit
