#pragma once
// The timing facts of one unit that plans are checked against (I4-I7): projector controller
// limits, camera limits, trigger latency bounds, the mirror settle margin and the task table.
// The YAML unit description (hw/unit_description) fills this in.
#include <string>
#include <vector>

#include "sched/time.hpp"

namespace procam::sched {

struct ProjectorTiming {
  std::string name;
  std::string controller = "generic";  // dlpc350, dlpc900, generic
  int max_planes_per_frame = 24;
  Nanos min_plane_exposure{0};
  // 0: the exposure of each plane equals its period (the slot). Otherwise the exposure set on
  // the controller, which must then be shorter than the period by min_dark_gap (DLPC350: 230 us).
  Nanos plane_exposure{0};
  Nanos min_dark_gap{0};
  double min_frame_rate_hz = 1;
  double max_frame_rate_hz = 1000;
};

struct CameraTiming {
  std::string name;
  double max_fps = 60;
  Nanos readout{0};  // after an exposure, before the sensor can be triggered again
  Nanos exposure{500'000};
  Nanos min_exposure{1'000};
  Nanos max_exposure{1'000'000'000};
  // From the trigger edge leaving the host to the start of exposure (GPIO, cable, sensor).
  Nanos trigger_latency_min{0};
  Nanos trigger_latency_max{0};
};

enum class TaskThread { Realtime, Worker };

struct TaskSpec {
  std::string name;
  int period_frames = 1;
  Nanos budget{0};
  int priority = 0;  // lower runs first among tasks released together
  TaskThread thread = TaskThread::Worker;
  bool essential = false;  // never dropped (display): runs late rather than not at all
};

struct UnitTiming {
  double frame_rate_hz = 60;
  int slots_per_frame = 24;
  Nanos settle{0};                  // DMD mirror settle after a plane change, before an exposure
  int max_pair_gap_slots = 1;       // I3: slots between a pattern and its complement (1 = adjacent)
  double budget_headroom = 0.2;     // I7: fraction of each frame left free of task budgets
  Nanos max_realtime_task{50'000};  // I7: real-time tasks only hand off (scanout, dispatch)
  int worker_threads = 1;
  std::vector<ProjectorTiming> projectors;
  std::vector<CameraTiming> cameras;
  std::vector<TaskSpec> tasks;
};

}  // namespace procam::sched
