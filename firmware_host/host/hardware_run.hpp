#pragma once
// procamd without --simulate: the unit on its real devices (docs/procamd.md, "Hardware mode").
// Loads the unit description, builds and validates its plan, opens every device it names through
// the real drivers (unit::HardwareUnit) and refuses with one line per missing device, writing
// nothing, when any is absent; then runs the executive and the unit's task table in one of
//   timing  the devices running the plan for --duration: frame lock, triggers, captures,
//           display hand-offs and controllers counted, the executive's timing statistics;
//   scan    the plan's hidden code sets captured and decoded per (camera, projector): decoded
//           column/row maps and masks into --out;
//   run     the test card displayed for --frames frames while the hidden scanning goes on.
// Calibrating with a real board is not wired (a refusal says so).
#include <cstdint>
#include <filesystem>
#include <string>

#include "firmware_host/unit/hardware_devices.hpp"
#include "sched/clock.hpp"
#include "sched/time.hpp"

namespace procam::host {

struct HardwareRunOptions {
  std::string unit_file;
  std::string mode = "timing";  // timing, scan, run
  sched::Nanos duration{10'000'000'000};
  std::filesystem::path out_dir = "out";
  std::int64_t frames = 600;          // run mode
  std::uint32_t trigger_control = 0;  // V4L2 vendor control id for external trigger
  bool progress = false;
};

// With the kernel's devices on the monotonic clock. Exit code: 0 ran, 1 a device is missing or
// the run failed (the frame lock never locked, say), 2 bad input.
int runHardware(const HardwareRunOptions& options);
// With the given devices and clock (tests point them at hw/sim's simulated devices).
int runHardware(const HardwareRunOptions& options, const unit::HardwareDevices& devices,
                sched::Clock& clock);

}  // namespace procam::host
