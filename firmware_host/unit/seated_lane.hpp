#pragma once
// A thread of the unit that runs posted jobs one after another, seated on the unit's clock: on
// the charged simulated clock it stands for a core of its own, so a job that computes 400 ms
// (a GPU drawing, a model update) occupies 400 ms of that core's time and delays nothing of the
// real-time thread's or the worker's, as on the target. What a job hands back must become
// visible to the others at the job's end in unit time, not when the host happened to run it:
// a job stamps its result with now() as it finishes (its own time), and a reader takes the
// result only once its own now() has reached that stamp (unit::Stamped).
//
// Jobs must not wait on the clock while they hold a lock another seated thread may take: on the
// lockstep clock only one seated thread runs at a time.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "sched/clock.hpp"

namespace procam::unit {

class SeatedLane {
 public:
  explicit SeatedLane(sched::Clock& clock);
  ~SeatedLane();  // runs what is queued, then ends the thread
  SeatedLane(const SeatedLane&) = delete;
  SeatedLane& operator=(const SeatedLane&) = delete;

  void post(std::function<void()> job);
  // Nothing queued and nothing running (a job posted now would start at once).
  bool idle() const;
  // Waits (on the clock) until every job posted so far has finished.
  void drain();
  std::uint64_t jobsDone() const;

 private:
  void loop();

  sched::Clock& clock_;
  std::unique_ptr<sched::Seat> seat_;
  std::unique_ptr<sched::Signal> work_, done_;
  mutable std::mutex mu_;
  std::deque<std::function<void()>> queue_;
  bool running_ = false, stop_ = false;
  std::uint64_t posted_ = 0, done_count_ = 0;
  std::thread thread_;
};

// A value one thread publishes at a unit time and others may read from then on.
template <class T>
struct Stamped {
  T value{};
  sched::TimePoint ready_at = sched::TimePoint::max();  // max: nothing published
  bool readyBy(sched::TimePoint now) const { return ready_at <= now; }
};

}  // namespace procam::unit
