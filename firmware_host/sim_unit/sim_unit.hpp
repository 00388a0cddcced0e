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
// and runs them through the unit's one run loop (firmware_host/unit/unit_run_loop.hpp, the same
// as HardwareUnit's), which makes a sched::Executive from the plan for every run() (counting
// frames from 0 in each run; the loop keeps the unit's own frame count across runs and the plan
// cycle is rotated so runs continue where the last one stopped). What is the simulated unit's
// own: the office's light for presented frames, the office's frame-start edges and the fault
// switches. docs/sim_unit.md has the wiring diagram.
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

#include "firmware_host/sim_unit/sim_unit_faults.hpp"
#include "firmware_host/unit/plan_runner.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"
#include "hw/unit_description.hpp"
#include "sched/cost_profile.hpp"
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
  // The unit's clock: free (nothing computed costs time; bit-exact runs) by default, charged for
  // the jobs that say whether the unit keeps its frame (DESIGN.md I11).
  sched::SimulatedClockOptions clock;
  // The host's CLOCK_MONOTONIC instead of a simulated clock (`clock` is then unused): frame
  // edges, triggers and exposures happen in real time, and whatever the office's simulation and
  // the unit's work take is late or missed as it would be on a unit this slow.
  bool real_time = false;
  // Modelled clock: what each task costs (a charged run's recording); the unit's seed draws.
  const sched::CostProfile* costs = nullptr;
};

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
  sched::Clock& clock();
  hw::sim::OfficeWorld& world();
  hw::sim::LightTransport& light();
  UnitStats stats() const;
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
