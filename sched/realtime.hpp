#pragma once
// Real-time thread set-up, following the cyclictest recipe: lock memory, prefault the stack,
// SCHED_FIFO below 99, pin to a CPU, and hold /dev/cpu_dma_latency at 0. Each step that is not
// permitted is skipped with a note; the caller prints them as one warning line and carries on.
#include <string>
#include <vector>

namespace procam::sched {

struct RealtimeOptions {
  bool lock_memory = true;
  bool fifo = false;
  int fifo_priority = 80;
  int cpu = -1;  // -1: do not pin
  bool dma_latency = true;
  std::size_t prefault_stack_bytes = 256 * 1024;
};

// The process's heap keeps the memory it has been given: no trimming back to the system and no
// separate mapping per large block (glibc's mallopt M_TRIM_THRESHOLD, M_MMAP_MAX), so once the
// first frames have allocated their buffers a buffer freed and allocated again (a capture's
// copy, a set's maps) reuses resident pages instead of faulting in fresh ones: about 75 faults,
// 0.2-0.4 ms, for each 640x480 image on this project's VM. The recipe of real-time Linux
// applications (the Linux Foundation's "HOWTO build a basic cyclic application", with
// mlockall); procamd applies it before anything else, on the simulated clock too, so that
// what a charged clock charges is what a unit would pay. False when glibc refused it.
bool keepHeapResident();

// Holds what the set-up acquired (the cpu_dma_latency file stays open while it lives).
class RealtimeSession {
 public:
  RealtimeSession() = default;
  ~RealtimeSession();
  RealtimeSession(const RealtimeSession&) = delete;
  RealtimeSession& operator=(const RealtimeSession&) = delete;

  // Applies the options to the calling thread (and the process, for memory locking).
  void apply(const RealtimeOptions& options);
  const std::vector<std::string>& notes() const { return notes_; }
  // "" when everything asked for took effect, else one line naming what did not.
  std::string warningLine() const;
  bool fifoActive() const { return fifo_active_; }

 private:
  std::vector<std::string> notes_;
  int dma_fd_ = -1;
  bool fifo_active_ = false;
};

}  // namespace procam::sched
