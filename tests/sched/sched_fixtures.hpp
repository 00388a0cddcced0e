#pragma once
// A unit description for sched tests, built in code so these tests need no YAML: one DLPC350-like
// projector at 60 Hz, 24 slots, and cameras with a 20 us settle margin and small trigger latency.
#include <time.h>

#include <cstdint>

#include "sched/plan_builder.hpp"
#include "sched/unit_timing.hpp"

namespace procam::sched::test {

// The calling thread's CPU time.
inline std::int64_t threadCpuNanos() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Spins until the calling thread has used `amount` of CPU time: real work for the charged clock,
// the same charge however loaded the host is.
inline void burnCpu(Nanos amount) {
  const std::int64_t until = threadCpuNanos() + amount.count();
  volatile std::uint64_t sink = 0;
  while (threadCpuNanos() < until)
    for (int i = 0; i < 1000; ++i) sink = sink + static_cast<std::uint64_t>(i);
}

inline UnitTiming testUnit(int projectors = 1, int cameras = 1) {
  using std::chrono::microseconds;
  UnitTiming u;
  u.frame_rate_hz = 60;
  u.slots_per_frame = 24;
  u.settle = microseconds(20);
  for (int p = 0; p < projectors; ++p) {
    ProjectorTiming pj;
    pj.name = "proj" + std::to_string(p);
    pj.controller = "dlpc350";
    pj.max_planes_per_frame = 24;
    pj.min_plane_exposure = microseconds(235);
    pj.min_dark_gap = microseconds(230);
    pj.min_frame_rate_hz = 50;
    pj.max_frame_rate_hz = 120;
    u.projectors.push_back(pj);
  }
  for (int c = 0; c < cameras; ++c) {
    CameraTiming cam;
    cam.name = "cam" + std::to_string(c);
    cam.max_fps = 60.5;
    cam.readout = microseconds(8000);
    cam.exposure = microseconds(600);
    cam.min_exposure = microseconds(10);
    cam.max_exposure = microseconds(100000);
    cam.trigger_latency_min = microseconds(2);
    cam.trigger_latency_max = microseconds(10);
    u.cameras.push_back(cam);
  }
  auto task = [](const char* name, int period, int budget_us, int prio, TaskThread th,
                 bool essential = false) {
    return TaskSpec{name, period, microseconds(budget_us), prio, th, essential};
  };
  u.tasks = {
      task("capture", 1, 500, 0, TaskThread::Worker),
      task("decode", 1, 2000, 1, TaskThread::Worker),
      task("triangulate", 12, 4000, 2, TaskThread::Worker),
      task("model", 12, 6000, 3, TaskThread::Worker),
      task("render", 1, 4000, 0, TaskThread::Worker, true),
      task("present", 1, 30, 0, TaskThread::Realtime, true),
      task("diagnostics", 6, 500, 9, TaskThread::Worker),
  };
  return u;
}

inline PlanRequest request(PlanKind kind, int patterns = 10) {
  PlanRequest r;
  r.kind = kind;
  r.code_patterns = patterns;
  return r;
}

}  // namespace procam::sched::test
