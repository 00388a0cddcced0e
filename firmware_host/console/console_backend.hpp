#pragma once
// What the diagnostics console (issue 9) asks of the unit. procamd implements ConsoleBackend; the
// HTTP server (console_server.hpp) only ever calls these, from its own threads, so every method
// must be safe to call off the real-time path and must never block the executive (the figures
// come from ExecutiveConsoleFeed, which the diagnostics task fills; see executive_feed.hpp).
#include <cstdint>
#include <expected>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sched/slot_plan.hpp"

namespace procam::console {

struct DeviceBackend {
  std::string device;   // "camera cam_left", "projector wall_north", "clock"
  std::string backend;  // "sim", "v4l2", "dlpc350", "simulated clock"
};

struct ConsoleStatus {
  std::string unit;                     // the unit description's name
  std::string mode;                     // "display", "scanning", "calibrating", "paused", ...
  std::string progress;                 // the last scan or calibration's progress ("" none)
  double uptime_s = 0;                  // on the unit's clock
  std::int64_t frames = 0;              // frames processed by the executive
  std::string lock_state;               // "unlocked", "locked", "holdover" (sched::FrameLock)
  double lock_phase_error_us = 0;       // last frame-start edge against the lock's prediction
  double lock_period_us = 0;            // the lock's period estimate (0 before any lock)
  std::vector<std::string> projectors;  // names, in unit order (index = projector number)
  std::vector<std::string> cameras;     // names, in unit order
  std::vector<DeviceBackend> backends;
  std::vector<std::string> errors;  // current problems, one sentence each
  bool viewer = false;              // the unit displays for a tracked viewer: image view/0
};

// The wake-latency histogram (1 us buckets, only the non-empty ones) and its figures.
struct LatencyView {
  struct Bucket {
    int us = 0;
    std::uint64_t count = 0;
  };
  std::vector<Bucket> buckets;
  std::uint64_t count = 0, overflow = 0;
  double min_us = 0, avg_us = 0, p99_us = 0, max_us = 0;
};

struct TaskView {
  std::string name;
  std::uint64_t runs = 0, overruns = 0, slips = 0, deferred = 0;
  double budget_us = 0, mean_us = 0, max_us = 0, p50_us = 0, p99_us = 0;
};

// Cumulative counters at one moment, for the counters-over-time plot.
struct CounterSample {
  std::int64_t frame = 0;
  double t_s = 0;  // unit clock
  std::uint64_t overruns = 0, slips = 0, invalidated = 0, dropped_frames = 0, usb_errors = 0;
};

// Reprojection residuals of the last calibration, per view (one board pose seen by one device).
struct ResidualView {
  std::string view;  // "cam_left pose 3", "wall_north pose 3"
  double rms_px = 0, max_px = 0;
  int points = 0;
};

// View: the viewer's desired image, what the display draws for the tracked eye (one viewer,
// index 0); only a backend whose unit displays content has it (the running job).
enum class ImageKind { Capture, ColumnMap, Depth, Coverage, Blend, View };
inline constexpr ImageKind kImageKinds[] = {ImageKind::Capture, ImageKind::ColumnMap,
                                            ImageKind::Depth,   ImageKind::Coverage,
                                            ImageKind::Blend,   ImageKind::View};
std::string_view imageKindName(ImageKind kind);  // "capture", "columns", "depth", ...
std::optional<ImageKind> parseImageKind(std::string_view name);
// Capture, ColumnMap and Depth are indexed by camera; Coverage and Blend by projector; View by
// viewer (0 only).
bool imageIndexedByCamera(ImageKind kind);

// The actions the console offers. The server checks names, projector numbers and pattern names
// (unit/display_test_patterns.hpp) before calling the backend, so a backend sees only well-formed
// requests.
//   test_pattern {projector, pattern}   pattern "none" returns the projector to normal display
//   scan {}  calibrate {}  pause {}  resume {}
struct ActionRequest {
  std::string name;
  std::map<std::string, std::string> args;  // "projector" -> "2", "pattern" -> "grid"
  std::string who;                          // the person who asked (required, logged)
};
inline constexpr std::string_view kActionNames[] = {"test_pattern", "scan", "calibrate", "pause",
                                                    "resume"};

class ConsoleBackend {
 public:
  virtual ~ConsoleBackend() = default;
  virtual ConsoleStatus status() = 0;
  virtual sched::SlotPlan plan() = 0;
  virtual double frameRateHz() = 0;
  virtual LatencyView latency() = 0;
  virtual std::vector<TaskView> tasks() = 0;
  virtual std::vector<CounterSample> counters() = 0;
  virtual std::vector<ResidualView> residuals() = 0;
  // PNG bytes, or nullopt when there is none yet (no capture so far, not calibrated yet).
  virtual std::optional<std::string> image(ImageKind kind, int index) = 0;
  // Carries out the action; an error says why it cannot be done now (scan while paused, ...).
  virtual std::expected<void, std::string> action(const ActionRequest& request) = 0;
};

}  // namespace procam::console
