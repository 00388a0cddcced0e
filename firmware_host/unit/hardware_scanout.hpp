#pragma once
// The display hand-off of hardware mode. The present task runs on the real-time thread with a
// budget of tens of microseconds, but a scanout blocks until its page flip (up to a frame). So
// each projector's scanout gets a thread of its own: present() only publishes the request for
// the next frame (a try_lock, never a wait: a busy hand-off is counted and the projector keeps
// its frame), and the thread asks the frame source for the packed frame, spreads its 24 slot
// bits over the video channels' bytes and presents it. A request not yet taken when the next one
// comes is superseded (counted: a display frame missed).
//
// The thread waits on a Signal of the unit's clock and holds a Seat on it, so on the lockstep
// simulated clock it runs in turn with the executive's threads (deterministically, taking no
// simulated time), and on the monotonic clock it is an ordinary thread woken by a semaphore.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/scanout.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "sched/clock.hpp"

namespace procam::unit {

struct ScanoutCounters {
  std::uint64_t requested = 0;   // requests published by the present task
  std::uint64_t presented = 0;   // frames the scanout showed
  std::uint64_t superseded = 0;  // requests replaced before the thread took them (missed)
  std::uint64_t repeated = 0;    // the source had no frame: the last one stays
  std::uint64_t busy = 0;        // the present task found the hand-off held (frame kept)
  std::uint64_t errors = 0;      // source or scanout refusals
  std::string last_error;
};

class ScanoutHandoff {
 public:
  ScanoutHandoff(sched::Clock& clock, std::unique_ptr<drivers::Scanout> scanout, int projector,
                 sched::Nanos timeout);
  ~ScanoutHandoff();
  ScanoutHandoff(const ScanoutHandoff&) = delete;
  ScanoutHandoff& operator=(const ScanoutHandoff&) = delete;

  // Starts the thread with the run's frame source (called from the thread that runs the unit).
  void start(FrameSource source);
  // Real-time thread: publishes the next frame's request; never blocks or allocates.
  void publish(const FrameRequest& request) noexcept;
  // Presents what is still pending, then ends the thread.
  void stop();
  ScanoutCounters counters() const;
  const drivers::Scanout& scanout() const { return *scanout_; }

 private:
  void loop();
  void show(const FrameRequest& request);

  sched::Clock& clock_;
  std::unique_ptr<drivers::Scanout> scanout_;
  int projector_;
  sched::Nanos timeout_;
  FrameSource source_;
  std::vector<std::uint8_t> packed_;  // 3 bytes a pixel, allocated once

  mutable std::mutex mu_;
  std::unique_ptr<sched::Signal> wake_, done_;
  std::unique_ptr<sched::Seat> seat_;
  FrameRequest pending_{};
  bool has_pending_ = false;
  bool stopping_ = false;
  std::thread thread_;

  std::atomic<std::uint64_t> requested_{0}, presented_{0}, superseded_{0}, repeated_{0}, busy_{0},
      errors_{0};
  std::string last_error_;  // under mu_
};

// Bit k of each CV_32SC1 word (slot k) to byte k / 8, bit k % 8 of the 3-byte packed pixel
// (planes 0-7, 8-15, 16-23: drivers::PackedFrameView's layout).
void packSlotWords(const cv::Mat& words, std::vector<std::uint8_t>& out);

}  // namespace procam::unit
