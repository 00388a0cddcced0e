#pragma once
// The one run loop of a unit, whichever devices it runs on: the executive with the unit's task
// table (capture, present, diagnostics, render), the capture task that matches each camera frame
// to the trigger that made it and restarts a stalled stream, the frame-lock marks, the grid
// carried from one run to the next and the unit's counters across runs.
//
// HardwareUnit (the real drivers) and SimUnit (the simulated office's devices behind the same
// drivers) both run through it and differ only in their UnitRunDevices: where a presented frame
// goes (a scanout thread, or the office's light), where the frame-start edges come from, and what
// the simulation does at each frame (its fault switches).
//
// Threads: execute() makes the calling thread the executive's real-time thread; the capture,
// render and diagnostics tasks run on its worker, the present task on the real-time thread.
#include <atomic>
#include <cstdint>
#include <expected>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera.hpp"
#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "firmware_host/unit/capture_match.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "hw/unit_description.hpp"
#include "sched/clock.hpp"
#include "sched/executive.hpp"
#include "sched/frame_grid.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::unit {

// A camera as the run loop reads it.
struct RunCamera {
  std::string name;
  drivers::Camera* driver = nullptr;  // null while closed (lent away): its frames wait
  drivers::FrameMatcher* matcher = nullptr;
  sched::Nanos exposure{0};
  // Called before each read: the simulated sensor turns the trigger edges it has seen into
  // frames (a real sensor does that by itself). Empty on hardware.
  std::function<void()> service;
  // The capture task's stall watch.
  int dry_runs = 0;                 // capture runs with triggers fired and no frame
  std::uint64_t fired_pending = 0;  // triggers since its last frame
  bool stalled = false;             // noticed and restarted
};

// What a unit's devices do for a run that the loop cannot do for them.
class UnitRunDevices {
 public:
  virtual ~UnitRunDevices() = default;
  // Before the executive starts: the devices ready (taken back after a lend), the scanouts given
  // the run's frame source; returns this run's frame-start edge source (null: the grid
  // free-runs). `base` is the unit frame of the run's frame 0.
  virtual std::expected<sched::EdgeSource*, std::string> beginRun(std::int64_t base,
                                                                  const FrameSource& source) = 0;
  // The present task of unit frame `unit_frame`, after that frame's triggers: every projector's
  // request for the next frame (`next`, starting at `start`) handed over.
  virtual void present(std::int64_t unit_frame, const sched::FramePlan& next,
                       sched::TimePoint start, const FrameSource& source, UnitStats& stats) = 0;
  // After the executive's last frame, before the last captures are collected.
  virtual void endRun(UnitStats& stats) = 0;
  // The diagnostics task: the projector controllers polled (reconnects, reprogramming).
  virtual void pollControllers(UnitStats& stats) = 0;
  // The devices' own counts added to the loop's (controller reconnects, sensor drops, scanouts).
  virtual void addCounters(UnitStats& stats) const = 0;
  // The first failure of a device during the run, "" while none: the run stops and returns it.
  virtual const std::string& failure() const = 0;
};

struct UnitRunOptions {
  bool keep_images = true;  // copy each capture's pixels into MatchedCapture (and the trace)
  sched::WakeLatency* injected_latency = nullptr;  // simulated clock only (sched::ExecutiveConfig)
  // Modelled clock: the tasks' costs, drawn from a seed that moves on with each run.
  const sched::CostProfile* costs = nullptr;
  std::uint64_t cost_seed = 1;
};

// A camera error (dequeue, release, restart): counted, the newest kept for the report.
struct CameraErrors {
  std::uint64_t count = 0;
  std::string last;
};

class CpuFrameComposer;

class UnitRunLoop {
 public:
  // `composer` draws the frames of a run whose hooks bring no frame source; it outlives the loop.
  UnitRunLoop(const hw::UnitDescription& unit, sched::Clock& clock, UnitRunDevices& devices,
              CpuFrameComposer& composer, UnitRunOptions options);

  // The cameras (the unit file's order) and the trigger sink; both may change between runs (a
  // lend and its return), never during one. A null sink: a unit without cameras.
  std::vector<RunCamera>& cameras() { return cams_; }
  void setTriggerSink(drivers::GpioTriggerSink* sink) { sink_ = sink; }
  UnitRunOptions& options() { return opt_; }

  // Runs `frames` frames of `plan` from its frame 0; the unit's frame count goes on across runs.
  std::expected<void, std::string> execute(const sched::SlotPlan& plan, std::int64_t frames,
                                           const RunHooks& hooks);
  // Ends the run in progress after its current frame, or the next run after its first; any
  // thread.
  void requestStop() { stop_asked_.store(true, std::memory_order_relaxed); }

  // The loop's counters with the devices' added.
  UnitStats stats() const;
  // The running executive's statistics so far (lock-free), for the run's hooks; nullopt outside.
  std::optional<sched::ExecutiveStats> runStats() const;
  std::int64_t nextFrame() const { return next_frame_; }
  const CameraErrors& cameraErrors() const { return camera_errors_; }
  // Real-time set-up notes of the last run (permissions not granted, say).
  const std::string& realtimeWarning() const { return realtime_warning_; }

 private:
  void captureTask(std::int64_t base);
  void deliver(RunCamera& cam, int index, const drivers::CapturedFrame& frame, std::int64_t base);
  void presentTask(sched::Executive& executive, const sched::SlotPlan& plan, std::int64_t f,
                   std::int64_t base, const FrameSource& source);
  void diagnosticsTask();
  void cameraError(const RunCamera& cam, const std::string& message);
  // From any thread: the default frame source runs on a scanout thread in hardware mode.
  void fail(std::string message);

  const hw::UnitDescription& unit_;
  sched::Clock& clock_;
  UnitRunDevices& devices_;
  CpuFrameComposer& composer_;
  UnitRunOptions opt_;
  std::vector<RunCamera> cams_;
  drivers::GpioTriggerSink* sink_ = nullptr;

  UnitStats st_;
  CameraErrors camera_errors_;
  LockMarks marks_;
  std::int64_t next_frame_ = 0;
  std::optional<sched::FrameGrid> carried_grid_;  // the last run's grid, when it ended locked
  std::string realtime_warning_;
  // The loop's own failure (the default frame source's), the first only. The present task on the
  // real-time thread reads only the flag, never the lock.
  std::atomic<bool> failed_{false};
  std::mutex failure_mu_;
  std::string failure_;
  std::atomic<bool> stop_asked_{false};
  bool stopped_early_ = false;  // the run ended on requestStop()
  const RunHooks* hooks_ = nullptr;
  std::atomic<sched::Executive*> exec_{nullptr};
};

}  // namespace procam::unit
