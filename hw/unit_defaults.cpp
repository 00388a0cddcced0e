#include "hw/unit_defaults.hpp"

#include <chrono>

namespace procam::hw {

using std::chrono::microseconds;

std::optional<sched::ProjectorTiming> controllerPreset(std::string_view controller) {
  sched::ProjectorTiming t;
  t.controller = std::string(controller);
  if (controller == "dlpc350") {
    t.max_planes_per_frame = 24;
    // FACTS.md (unconfirmed): 4225 Hz at most for 1-bit planes, so no plane shorter than
    // 1/4225 s, rounded up to the nanosecond.
    t.min_plane_exposure = sched::Nanos(236'687);
    t.plane_exposure = sched::Nanos(0);
    t.min_dark_gap = microseconds(230);
    // 24 planes a frame from the video port: 60 Hz is the top (1440 planes/s).
    t.min_frame_rate_hz = 50;
    t.max_frame_rate_hz = 60;
    return t;
  }
  if (controller == "dlpc900") {
    t.max_planes_per_frame = 24;
    t.min_plane_exposure = microseconds(105);
    t.min_dark_gap = sched::Nanos(0);
    t.min_frame_rate_hz = 50;
    t.max_frame_rate_hz = 120;
    return t;
  }
  if (controller == "generic") return t;
  return std::nullopt;
}

int controllerPlaneLimit(std::string_view controller) {
  return controller == "generic" ? 64 : 24;
}

std::vector<sched::TaskSpec> defaultTasks() {
  using sched::TaskThread;
  auto task = [](const char* name, int period, int budget_us, int priority, TaskThread thread,
                 bool essential) {
    return sched::TaskSpec{name, period, microseconds(budget_us), priority, thread, essential};
  };
  // Per frame on the worker: 1000 + 2500 + 2500 + 8000/4 + 4000 + 3000/30 = 12.1 ms of the
  // 13.3 ms that 20% headroom leaves in 16.7 ms. render runs first among the released tasks so
  // the display is never the one that waits.
  return {
      task("capture", 1, 1000, 10, TaskThread::Worker, false),
      task("decode", 1, 2500, 20, TaskThread::Worker, false),
      task("triangulate", 1, 2500, 30, TaskThread::Worker, false),
      task("model", 4, 8000, 40, TaskThread::Worker, false),
      task("render", 1, 4000, 5, TaskThread::Worker, true),
      task("present", 1, 30, 0, TaskThread::Realtime, true),
      task("diagnostics", 30, 3000, 90, TaskThread::Worker, false),
  };
}

}  // namespace procam::hw
