#pragma once
// The simulated unit: one projector-camera unit in the simulated office, driven through the real
// driver code on the simulated clock (issue 8). It owns
//   SimulatedClock -> OfficeWorld + LightTransport (the room and its light),
//   SimGpioChip: trigger output line per camera, wired to each SimTriggeredCamera's input,
//   per camera a SimV4l2Device + SimTriggeredCamera (its frames are LightTransport::capture of
//   the exposure the trigger started) read back through drivers::V4l2Camera,
//   drivers::GpioTriggerSink (the executive's triggers), drivers::FrameMatcher per camera,
//   SimFrameEdges (the projectors' frame-start edges, so the frame lock follows the office's rate
//   error), a simulated DLPC350 + drivers::Dlpc350 per USB-controlled projector,
// and builds a sched::Executive from the unit's plan for every run() (the executive counts frames
// from 0 in each run; SimUnit keeps the unit's own frame count across runs and rotates the plan
// cycle so runs continue where the last one stopped). docs/sim_unit.md has the wiring diagram.
//
// Threads: run() makes the calling thread the executive's real-time thread; the hooks run on the
// executive's threads ("capture", "render" and "diagnostics" on the worker, the frame source on
// the real-time thread inside "present"), one at a time on the lockstep clock.
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/plan_runner.hpp"
#include "firmware_host/unit/sim_unit_faults.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"
#include "hw/unit_description.hpp"
#include "sched/simulated_clock.hpp"
#include "sched/slot_plan.hpp"
#include "sched/task_stats.hpp"

namespace procam::hw::sim {
class SimGpioChip;
class SimV4l2Device;
class SimDlpc350;
}  // namespace procam::hw::sim

namespace procam::unit {

class CpuFrameComposer;

struct SimUnitOptions {
  std::uint64_t seed = 1;  // GPIO jitter, camera latency jitter, frame-edge jitter, faults
  // false: cameras still expose, stream and match, but no light transport runs (the image of a
  // MatchedCapture is empty) and the projectors' frames are not shown in the office: the mode of
  // long runs that test timing, counters and memory.
  bool captures = true;
  // A simulated DLPC350 behind the real driver for every projector, also those the unit file
  // calls "generic" (its own dlpc350 projectors always get one).
  bool dlpc350_for_all = false;
  SimUnitFaults faults;  // all off by default (sim_unit_faults.hpp)
};

// One camera frame, matched (or not) to the trigger that made it. Valid only when the matcher
// matched it to a valid trigger and the frame lock was locked when that trigger fired (the
// frames of a run before the lock locks are run, but their captures are "frame lock not locked").
struct MatchedCapture {
  int camera = 0;
  int projector = -1;      // the projector the trigger's slot captures (-1: no trigger)
  std::int64_t frame = 0;  // unit frame of the trigger (SimUnit's count across runs)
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

// The simulated unit's devices below the drivers, lent to another holder (hardware mode's
// drivers, through sim_unit_devices.hpp). Pointers into the SimUnit: they live as long as it.
struct SimUnitDevices {
  // Camera c's trigger output is its triggerLine(c), wired to cameraInputLine(c); other lines
  // are free (a projector's frame-start input, say).
  hw::sim::SimGpioChip* chip = nullptr;
  struct Camera {
    hw::sim::SimV4l2Device* node = nullptr;
    // The sensor turns the trigger edges seen so far into frames on the node (on a unit the
    // sensor does that by itself; here whoever reads the node calls it first).
    std::function<void()> service;
  };
  std::vector<Camera> cameras;                    // the unit file's order
  std::vector<hw::sim::SimDlpc350*> controllers;  // the unit file's order; null: none
  std::uint32_t trigger_control = 0;  // the sensors' vendor control for external trigger
};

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

struct SimUnitStats;
struct RunHooks {
  std::function<void(const MatchedCapture&)> on_capture;  // every camera frame, valid or not
  FrameSource frame_source;  // empty: the CPU frame composer (cpu_frame_composer.hpp), grey 0.5
  std::function<void(const SimUnitStats&)> on_diagnostics;  // in the diagnostics task
  // In the table's "render" task (worker), when set; empty: the task stays a no-op.
  std::function<void(const RenderRequest&)> on_render;
};

struct SimUnitStats {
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

class SimUnit : public PlanRunner {
 public:
  static std::expected<std::unique_ptr<SimUnit>, std::string> create(
      const std::string& unit_file, const std::string& installation_file,
      SimUnitOptions options = {});
  // From parsed descriptions (tests that edit the installation).
  static std::expected<std::unique_ptr<SimUnit>, std::string> create(
      hw::UnitDescription unit, hw::sim::Installation installation, SimUnitOptions options = {});
  ~SimUnit() override;
  SimUnit(const SimUnit&) = delete;
  SimUnit& operator=(const SimUnit&) = delete;

  // Runs `frames` frames of the unit's plan (continuing its cycle) with the hooks bound.
  std::expected<void, std::string> run(std::int64_t frames, const RunHooks& hooks = {});
  // Runs `frames` frames of another plan (same projectors, cameras and slots), from its frame 0.
  std::expected<void, std::string> runPlan(const sched::SlotPlan& plan, std::int64_t frames,
                                           const RunHooks& hooks = {}) override;

  const hw::UnitDescription& unit() const override;
  const SimUnitOptions& options() const;
  const sched::SlotPlan& plan() const override;  // the unit's plan
  bool capturesImages() const override { return options().captures; }
  sched::SimulatedClock& clock();
  hw::sim::OfficeWorld& world();
  hw::sim::LightTransport& light();
  SimUnitStats stats() const;
  std::int64_t nextFrame() const;  // the unit frame the next run starts with
  // The projector whose frame-start edges the frame lock follows.
  int edgeProjector() const;
  // GPIO lines as assigned (from the unit file, or chosen when it names none).
  unsigned triggerLine(int camera) const;
  unsigned cameraInputLine(int camera) const;
  // Whether projector j has a (simulated DLPC350) controller behind the real driver.
  bool hasController(int projector) const;
  // The default frame source's composer: set what the display slots show.
  CpuFrameComposer& composer();

  // For a console or supervisor running the unit in a thread of its own (additive, issue 9):
  // ends the run() in progress after its current frame; safe from any thread. The unit's frame
  // count then goes on from the frames that ran. Asked between runs, it ends the next run after
  // its first frame.
  void requestStop();
  // The running executive's statistics so far (sched::Executive::stats(), lock-free), for the
  // run's hooks; nullopt outside a run.
  std::optional<sched::ExecutiveStats> runStats() const;

  // For hardware mode in the simulated office (additive, sim_unit_devices.hpp): lends the
  // devices below the drivers. The SimUnit's own drivers let go of what two holders cannot share,
  // as on a kernel: the trigger lines (its GpioTriggerSink's request) and the cameras' V4L2
  // streams and buffers. Its next run() takes them back, and fails naming the line or node while
  // another holder still has them. Not during a run.
  SimUnitDevices lendDevices();

  struct Impl;

 private:
  explicit SimUnit(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::unit
