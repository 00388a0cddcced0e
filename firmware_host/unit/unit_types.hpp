#pragma once
// What every unit (the hardware unit over the real drivers, the simulated unit over hw/sim's
// devices) and every stage above them (calibration, scanning, the display, the console) share
// about a run: the matched captures it delivers, the frames its present and render tasks ask
// for, the hooks a stage binds, and the unit's counters.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "sched/clock.hpp"
#include "sched/slot_plan.hpp"
#include "sched/task_stats.hpp"
#include "sched/time.hpp"

namespace procam::unit {

// One camera frame, matched (or not) to the trigger that made it. Valid only when the matcher
// matched it to a valid trigger and the frame lock was locked when that trigger fired (the
// frames of a run before the lock locks are run, but their captures are "frame lock not locked").
struct MatchedCapture {
  int camera = 0;
  int projector = -1;      // the projector the trigger's slot captures (-1: no trigger)
  std::int64_t frame = 0;  // unit frame of the trigger (the unit's count across runs)
  int slot = 0;
  sched::SlotRole role = sched::SlotRole::Dark;
  int pattern = -1;  // code pattern index of pattern/complement slots
  bool valid = false;
  std::string_view reason;            // "" when valid; static text otherwise
  sched::TimePoint exposure_start{};  // the frame's start-of-exposure timestamp
  sched::Nanos exposure{0};
  cv::Mat image;  // CV_8UC1 or CV_16UC1, the camera's read-out; empty when captures are off
};

// What the present task asks for: the packed frame projector `projector` shows in unit frame
// `frame` (the frame after the one being presented in), whose slots `slots` describes.
struct FrameRequest {
  int projector = 0;
  std::int64_t frame = 0;
  const std::vector<sched::Slot>* slots = nullptr;  // the plan's slots of that projector
  sched::TimePoint start{};                         // that frame's start on the unit clock
};
// Returns the packed frame (CV_32SC1 of the projector's size, bit k = slot k) or an empty Mat
// when it has none ready: the projector then keeps showing its last frame (counted).
using FrameSource = std::function<cv::Mat(const FrameRequest&)>;

// What the render task asks for (RunHooks::on_render, on the worker thread): every projector's
// packed frame of unit frame `frame`, to be handed to the present task through a lock-free
// hand-off (display_frame_handoff.hpp). The task released in frame N asks for frame N + 2, which
// the present task of frame N + 1 hands over, so a render has a whole frame; the first release
// of a run also asks for N + 1 (unit_task_table.hpp, RenderTask).
struct RenderRequest {
  std::int64_t frame = 0;
  const sched::FramePlan* slots = nullptr;  // the plan's frame: slots of every projector
  sched::TimePoint start{};                 // that frame's start on the unit clock (nominal)
};

// A decode task's run as on_decode sees it: the unit time its budget ends, on the unit's clock
// (work that can wait is left for the next run once it is reached).
struct DecodeRun {
  const sched::Clock* clock = nullptr;
  sched::TimePoint budget_end{};
};

struct UnitStats;
struct RunHooks {
  std::function<void(const MatchedCapture&)> on_capture;  // every camera frame, valid or not
  FrameSource frame_source;  // empty: the CPU frame composer (cpu_frame_composer.hpp), grey 0.5
  std::function<void(const UnitStats&)> on_diagnostics;  // in the diagnostics task
  // In the table's "render" task (worker), when set; empty: the task stays a no-op.
  std::function<void(const RenderRequest&)> on_render;
  // In the table's "decode" task (worker), when set: the work on the captures on_capture kept
  // (the capture task only dequeues and matches, within its own budget). Empty: a no-op.
  std::function<void(const DecodeRun&)> on_decode;
  // Asked in every frame's present task, when set: true ends the run after that frame, as
  // requestStop() does (a signal's stop within one frame of unit time). It must be cheap and
  // never block: it runs in the real-time thread.
  std::function<bool()> stop;
};

struct UnitStats {
  std::int64_t frames = 0;  // unit frames run, all runs together
  std::int64_t runs = 0;
  // Display (present task).
  std::uint64_t presents = 0;          // projector frames handed to the office
  std::uint64_t present_repeats = 0;   // the source had no frame: the last one stayed
  std::uint64_t present_refused = 0;   // the projector was absent and took nothing
  std::uint64_t projector_losses = 0;  // projector outages noticed (first refused frame)
  std::uint64_t projector_returns = 0;
  // Captures, all cameras.
  std::uint64_t captures = 0, captures_valid = 0;
  std::uint64_t invalid_unlocked = 0;   // trigger fired while the frame lock was not locked
  std::uint64_t invalid_late = 0;       // matched to a late trigger (I8)
  std::uint64_t invalid_unmatched = 0;  // no trigger, duplicate, ambiguous, corrupt, not monotonic
  std::uint64_t missed_triggers = 0;    // trigger windows that closed without a frame
  std::uint64_t sequence_drops = 0;     // frames the cameras reported lost (sequence gaps)
  std::uint64_t sensor_drops = 0;       // frames the simulated sensors lost (the injected fault)
  std::uint64_t camera_stalls = 0;      // a camera seen delivering nothing for several frames
  std::uint64_t camera_restarts = 0;    // stream restarts (STREAMOFF/STREAMON) after a stall
  std::uint64_t camera_recoveries = 0;  // frames again after a stall
  // Projector controllers (USB).
  std::uint64_t usb_errors = 0;             // failed status polls
  std::uint64_t controller_reconnects = 0;  // driver's reconnects, all controllers
  std::uint64_t controller_reprograms = 0;  // sequences programmed again after a power cycle
  // Executive, all runs together.
  std::uint64_t triggers = 0, triggers_late = 0, triggers_skipped = 0;
  std::int64_t frames_skipped = 0;
  std::uint64_t injected_late_wakes = 0;
  sched::ExecutiveStats last_run;  // the last run's executive statistics
  std::uint64_t trace_hash = 0;    // executive traces and every capture's outcome (and pixels)
  std::string report() const;
};

}  // namespace procam::unit
