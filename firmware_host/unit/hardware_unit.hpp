#pragma once
// The hardware unit: one projector-camera unit on its real devices, opened from the unit
// description through HardwareDevices (hardware_devices.hpp) and run by the same run loop,
// executive and task table as the simulated unit (unit_run_loop.hpp, unit_task_table.hpp):
//   frame lock   GpioEdgeSource on the first projector's frame_start_line (TRIG_OUT_2),
//   triggers     GpioTriggerSink on the cameras' trigger_line outputs (one bulk request),
//   capture      V4l2Camera (or LibcameraCamera) frames through the FrameMatcher, as MatchedCapture
//                (capture_match.hpp: the code SimUnit's capture task uses),
//   controllers  Dlpc350 over the USB transport, programmed with the plan and started,
//   present      the next frame's request handed to a scanout thread per projector
//                (hardware_scanout.hpp), which composes, packs and page-flips it,
//   diagnostics  controller status polls (reconnect and reprogram after a power cycle).
// Opening refuses a unit whose devices are absent with one line per missing device: the unit
// file, the device's list entry and key, the value, what the driver said and what was expected.
//
// Threads: run() makes the calling thread the executive's real-time thread; capture and
// diagnostics run on its worker; each scanout has its thread. The clock is the caller's: the
// monotonic clock on a unit, the lockstep simulated clock when the devices are hw/sim's.
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <vector>

#include "firmware_host/unit/hardware_devices.hpp"
#include "firmware_host/unit/hardware_scanout.hpp"
#include "firmware_host/unit/plan_runner.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "hw/unit_description.hpp"
#include "sched/clock.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit {

class CpuFrameComposer;

struct HardwareUnitOptions {
  // V4L2 has no standard external-trigger control: the sensor's vendor control id (0: none, and
  // a camera with a trigger line is then refused by the V4L2 driver, which says so).
  std::uint32_t v4l2_trigger_control = 0;
  sched::Nanos scanout_timeout{50'000'000};  // a page flip that takes longer is an error
  sched::Nanos match_tolerance{50'000};      // frame matcher: slack around the trigger window
  bool keep_images = true;                   // copy each capture's pixels into MatchedCapture
};

// What hardware mode counts beyond UnitStats (whose fields it fills the same way).
struct HardwareCounters {
  std::uint64_t frame_edges = 0;     // frame-start edges read from the GPIO input
  std::uint64_t edge_errors = 0;     // failed edge reads
  std::uint64_t trigger_pulses = 0;  // pulses the GPIO sink wrote
  std::uint64_t trigger_write_errors = 0;
  std::uint64_t present_superseded = 0;  // requests a scanout thread had not taken in time
  std::uint64_t present_busy = 0;        // the present task found a hand-off held
  std::uint64_t scanout_errors = 0;
  std::uint64_t camera_errors = 0;  // dequeue/release failures
  std::string last_error;           // the newest scanout or camera error, for the report
  std::string report() const;
};

class HardwareUnit final : public PlanRunner {
 public:
  static std::expected<std::unique_ptr<HardwareUnit>, std::string> open(
      hw::UnitDescription unit, sched::Clock& clock, const HardwareDevices& devices,
      HardwareUnitOptions options = {});
  ~HardwareUnit() override;
  HardwareUnit(const HardwareUnit&) = delete;
  HardwareUnit& operator=(const HardwareUnit&) = delete;

  // Runs `frames` frames of the unit's plan (continuing its cycle) with the hooks bound.
  std::expected<void, std::string> run(std::int64_t frames, const RunHooks& hooks = {});
  // Runs `frames` frames of another plan (same projectors, cameras and slots), from its frame 0
  // (PlanRunner: calibration and scanning through RigPlaneCapture). The DLPC350s are programmed
  // with that plan for the run (its planes may light other LEDs than the unit's) and with the
  // unit's plan again after it.
  std::expected<void, std::string> runPlan(const sched::SlotPlan& plan, std::int64_t frames,
                                           const RunHooks& hooks = {}) override;
  // HardwareUnitOptions::keep_images.
  bool capturesImages() const override;
  // Ends the current run at the next frame (any thread; a signal handler's flag poller).
  void requestStop();

  const hw::UnitDescription& unit() const override;
  const sched::SlotPlan& plan() const override;
  CpuFrameComposer& composer();
  UnitStats stats() const;
  HardwareCounters counters() const;
  std::int64_t nextFrame() const;
  int edgeProjector() const;
  // One line per opened device: "camera cam0: /dev/video0 (uvcvideo ...)".
  std::vector<std::string> devices() const;
  // Real-time set-up notes of the last run (permissions not granted, say).
  std::string realtimeWarning() const;

  struct Impl;

 private:
  explicit HardwareUnit(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::unit
