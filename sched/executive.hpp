#pragma once
// The fixed-period executive: one real-time thread wakes at each frame start (locked to the
// projector's frame-start edges when an EdgeSource is given), fires the frame's camera triggers
// at their slot times, runs the short real-time tasks inline and releases worker tasks to a
// worker thread. Counters are exact; run-time samples leave the real-time thread through a
// lock-free ring (I10). See docs/ARCHITECTURE.md for the task rules (overrun, slip, deferred).
#include <atomic>
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sched/clock.hpp"
#include "sched/cost_profile.hpp"
#include "sched/frame_grid.hpp"
#include "sched/frame_lock.hpp"
#include "sched/realtime.hpp"
#include "sched/slot_plan.hpp"
#include "sched/spsc_ring.hpp"
#include "sched/task_stats.hpp"
#include "sched/trigger_sink.hpp"
#include "sched/unit_timing.hpp"

namespace procam::sched {

struct TaskContext {
  std::int64_t frame;  // the frame the run was released for
  TimePoint release;   // that frame's start
  Clock& clock;
};
using TaskFn = std::function<void(const TaskContext&)>;

struct ExecutiveConfig {
  UnitTiming unit;
  SlotPlan plan;
  TimePoint epoch{};  // start of frame 0 before any lock
  FrameLockConfig lock;
  RealtimeOptions realtime;  // applied to the real-time thread on the monotonic clock only
  WakeLatency* injected_latency = nullptr;  // simulated clock: delay of every real-time wake
  // Modelled clock: each task run is charged a cost drawn from its task's percentiles (tasks the
  // profile lacks cost nothing), from a generator per task seeded with cost_seed.
  const CostProfile* costs = nullptr;
  std::uint64_t cost_seed = 1;
};

class Executive {
 public:
  Executive(Clock& clock, ExecutiveConfig config, TriggerSink* triggers,
            EdgeSource* frame_edges = nullptr);
  ~Executive();
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  // Gives a task of the table its body; unbound tasks run as no-ops (their timing still counts).
  std::expected<void, std::string> bind(const std::string& task, TaskFn fn);

  // Runs frames 0..frames-1 (or until requestStop() when frames < 0) with the calling thread as
  // the real-time thread. The worker thread lives for the duration of the call.
  void run(std::int64_t frames);
  void requestStop() { stop_.store(true, std::memory_order_relaxed); }

  // A consistent snapshot; safe from any thread, never blocks the real-time thread.
  ExecutiveStats stats() const;
  const FrameGrid& grid() const { return grid_; }
  // The frame lock's state now (with an EdgeSource; without one the grid free-runs): a relaxed
  // atomic load, safe on the real-time thread, unlike stats(), which copies under a mutex.
  LockState lockState() const {
    return static_cast<LockState>(lock_state_.load(std::memory_order_relaxed));
  }
  // Real-time set-up notes from the last run (empty in simulation).
  std::string realtimeWarning() const { return realtime_warning_; }

 private:
  struct Sample {
    enum Kind : std::uint8_t { Wake, RealtimeTask } kind;
    std::uint16_t task;
    std::int64_t value_ns;
  };
  struct Release {
    std::uint16_t task;
    std::int64_t frame;
    TimePoint at;
  };
  struct TaskSlot;  // per-task state (definition in the .cpp)

  void realtimeLoop(std::int64_t frames);
  void processFrame(std::int64_t frame, TimePoint woke);
  void followEdges(std::int64_t frame, TimePoint now);
  void releaseTasks(std::int64_t frame, TimePoint release);
  void fireTriggers(std::int64_t frame);
  void skipFrames(std::int64_t from, std::int64_t to);
  void workerLoop();
  void absorb(const Release& r);
  void runWorkerTask(std::size_t index);
  void runTask(TaskSlot& slot, std::size_t index, const Release& r);
  void drainSamples();
  void hashRt(std::uint64_t a, std::uint64_t b, std::uint64_t c);
  void hashWorker(std::uint64_t a, std::uint64_t b, std::uint64_t c);

  Clock& clock_;
  ExecutiveConfig cfg_;
  TriggerSink* triggers_;
  EdgeSource* edges_;
  FrameGrid grid_;
  FrameLock lock_;
  Nanos nominal_period_;

  std::vector<std::unique_ptr<TaskSlot>> tasks_;
  std::vector<std::size_t> worker_order_;  // worker tasks by priority

  SpscRing<Sample, 1 << 14> samples_;
  SpscRing<Release, 1 << 10> releases_;
  std::unique_ptr<Signal> work_ready_;
  std::unique_ptr<Signal> worker_done_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finishing_{false};

  // Exact counters, written by the real-time thread only.
  std::atomic<std::int64_t> frames_{0}, frames_skipped_{0};
  std::atomic<std::uint64_t> fired_{0}, invalid_late_{0}, invalid_skipped_{0};
  std::atomic<std::uint64_t> rt_hash_{0xcbf29ce484222325ull}, worker_hash_{0xcbf29ce484222325ull};
  std::atomic<int> lock_state_{0};
  std::atomic<double> lock_period_ns_{0};
  std::atomic<std::int64_t> lock_phase_ns_{0};

  mutable std::mutex collector_mu_;  // never taken by the real-time thread
  LatencyHistogram wake_hist_;
  std::string realtime_warning_;
};

}  // namespace procam::sched
