#include "firmware_host/display/display_frame_handoff.hpp"

namespace procam::unit {

DisplayFrameHandoff::DisplayFrameHandoff(int projectors) {
  for (int j = 0; j < projectors; ++j) rings_.push_back(std::make_unique<Ring>());
}

bool DisplayFrameHandoff::publishOne(Ring& ring, std::int64_t frame, cv::Mat words) {
  // Candidates in order of preference: the slot already holding this frame (a frame made again
  // replaces itself), an empty one, then the oldest frame. A slot the reader pinned between the
  // look and the exchange is passed over; the reader pins one slot at a time, so with kDepth
  // slots a few tries always find one.
  std::array<bool, kDepth> passed{};
  for (int attempt = 0; attempt < kDepth; ++attempt) {
    // Rank: 0 this frame, 1 empty, 2 a frame (the oldest first).
    const auto rank = [frame](std::int64_t s) { return s == frame ? 0 : s == kEmpty ? 1 : 2; };
    int best = -1;
    std::int64_t best_state = 0;
    for (int i = 0; i < kDepth; ++i) {
      if (passed[static_cast<std::size_t>(i)]) continue;
      const std::int64_t s =
          ring[static_cast<std::size_t>(i)].state.load(std::memory_order_relaxed);
      if (s <= pinned(0)) continue;  // the reader holds it
      if (best < 0 || rank(s) < rank(best_state) ||
          (rank(s) == rank(best_state) && s < best_state)) {
        best = i;
        best_state = s;
      }
    }
    if (best < 0) return false;
    Slot& slot = ring[static_cast<std::size_t>(best)];
    std::int64_t expected = best_state;
    // Acquire: the reader's last copy of these words happened before we overwrite them.
    if (!slot.state.compare_exchange_strong(expected, kWriting, std::memory_order_acquire,
                                            std::memory_order_relaxed)) {
      passed[static_cast<std::size_t>(best)] = true;
      continue;
    }
    slot.words = std::move(words);  // the old words' reference is dropped here, on the writer
    slot.state.store(frame, std::memory_order_release);
    return true;
  }
  return false;
}

std::expected<void, std::string> DisplayFrameHandoff::publish(std::int64_t frame,
                                                              std::vector<cv::Mat> words) {
  if (words.size() != rings_.size())
    return std::unexpected("display hand-off: frame " + std::to_string(frame) + ": " +
                           std::to_string(words.size()) + " projector frames, expected " +
                           std::to_string(rings_.size()));
  if (frame < 0)
    return std::unexpected("display hand-off: frame " + std::to_string(frame) +
                           ": expected a frame number >= 0");
  for (std::size_t j = 0; j < rings_.size(); ++j) {
    if (words[j].empty()) continue;
    if (!publishOne(*rings_[j], frame, std::move(words[j])))
      return std::unexpected("display hand-off: frame " + std::to_string(frame) + " projector " +
                             std::to_string(j) + ": every slot held by the reader");
  }
  published_.fetch_add(1, std::memory_order_relaxed);
  if (frame > newest_.load(std::memory_order_relaxed))
    newest_.store(frame, std::memory_order_relaxed);
  return {};
}

cv::Mat DisplayFrameHandoff::take(int projector, std::int64_t frame) {
  if (projector < 0 || projector >= projectors() || frame < 0) {
    missing_.fetch_add(1, std::memory_order_relaxed);
    return {};
  }
  Ring& ring = *rings_[static_cast<std::size_t>(projector)];
  for (Slot& slot : ring) {
    std::int64_t expected = frame;
    if (slot.state.load(std::memory_order_relaxed) != frame) continue;
    // Acquire: the writer's words of this frame are visible once the pin succeeds.
    if (!slot.state.compare_exchange_strong(expected, pinned(frame), std::memory_order_acquire,
                                            std::memory_order_relaxed))
      break;  // the writer took the slot for a newer frame: this one is gone
    cv::Mat words = slot.words;
    // Release: the copy above happens before the writer may take the slot again.
    slot.state.store(frame, std::memory_order_release);
    taken_.fetch_add(1, std::memory_order_relaxed);
    return words;
  }
  missing_.fetch_add(1, std::memory_order_relaxed);
  return {};
}

DisplayFrameHandoff::Counts DisplayFrameHandoff::counts() const {
  Counts c;
  c.published = published_.load(std::memory_order_relaxed);
  c.taken = taken_.load(std::memory_order_relaxed);
  c.missing = missing_.load(std::memory_order_relaxed);
  c.newest = newest_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace procam::unit
