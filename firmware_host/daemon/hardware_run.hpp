#pragma once
// procamd without --simulate: the unit on its real devices (docs/procamd.md, "Hardware mode").
// Loads the unit description, builds and validates its plan, opens every device it names through
// the real drivers (unit::HardwareUnit) and refuses with one line per missing device, writing
// nothing, when any is absent; then runs the executive and the unit's task table in one of
//   timing  the devices running the plan for --duration: frame lock, triggers, captures,
//           display hand-offs and controllers counted, the executive's timing statistics;
//   calibrate  a technician holds the chessboard (--board) at --views views per projector,
//              told on stderr how and confirming with Enter (hardware_technician.hpp); the
//              planes go through the executive and drivers (RigPlaneCapture): calib.yml and
//              report.md with each device's RMS;
//   scan    without --calib: the plan's hidden code sets captured and decoded per (camera,
//           projector): decoded column/row maps and masks into --out; with --calib: every
//           calibrated projector's codes shown visibly, the surface model (model.ply), a depth
//           PNG per camera and report.md (hardware_stages.hpp);
//   run     without --calib: the test card displayed for --frames frames while the hidden
//           scanning goes on; with --calib: a scan first (the model is the room as it is now),
//           then the display pipeline renders --content (or the test card) for the unit file's
//           viewer onto the model, with the hidden scanning's sparse model updates
//           (hardware_display.hpp); a projector the update finds drifted is autocalibrated
//           from its codes and the display rebuilt, each event on stderr and in report.md, the
//           recovered poses in calib_recovered.yml.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"

#include "firmware_host/unit/hardware_devices.hpp"
#include "sched/clock.hpp"
#include "sched/time.hpp"

namespace procam::host {

struct HardwareRunOptions {
  std::string unit_file;
  std::string mode = "timing";  // timing, calibrate, scan, run
  sched::Nanos duration{10'000'000'000};
  std::filesystem::path out_dir = "out";
  std::int64_t frames = 600;          // run mode
  std::uint32_t trigger_control = 0;  // V4L2 vendor control id for external trigger
  bool progress = false;              // stage and frame progress (logging/progress.hpp)
  // calibrate
  std::string board;              // "chess:COLSxROWS:MM"
  int views = 5;                  // per projector
  std::istream* input = nullptr;  // the technician's Enter; nullptr: stdin
  // Tests: a board session other than the technician's (the simulated office's board).
  std::function<std::expected<unit::BoardSession, std::string>(const hw::UnitDescription&)>
      board_session;
  // scan, run
  std::string calibration_file;  // "" : decoded maps (scan) or the test card (run)
  // run with a calibration
  std::filesystem::path content;                  // "" the test card
  std::optional<cv::Vec3d> look_at_mm;            // nullopt: the model's centre
  cli::HostPort tracker_listen{"0.0.0.0", 7800};  // a tracked viewer's UDP input
  std::int64_t render_every = 60;
  std::function<void(std::int64_t, unit::DisplayPipeline&, const unit::Gaze&)> on_display_frame;
};

// With the kernel's devices on the monotonic clock. Exit code: 0 ran, 1 a device is missing or
// the run failed (the frame lock never locked, say), 2 bad input.
int runHardware(const HardwareRunOptions& options);
// With the given devices and clock (tests point them at hw/sim's simulated devices).
int runHardware(const HardwareRunOptions& options, const unit::HardwareDevices& devices,
                sched::Clock& clock);

}  // namespace procam::host
