#include "firmware_host/unit/seated_lane.hpp"

namespace procam::unit {

SeatedLane::SeatedLane(sched::Clock& clock)
    : clock_(clock),
      seat_(clock.reserveSeat()),
      work_(clock.makeSignal()),
      done_(clock.makeSignal()),
      thread_([this] { loop(); }) {}

SeatedLane::~SeatedLane() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  work_->notify();
  thread_.join();
}

void SeatedLane::post(std::function<void()> job) {
  {
    std::lock_guard lock(mu_);
    queue_.push_back(std::move(job));
    ++posted_;
  }
  work_->notify();
}

bool SeatedLane::idle() const {
  std::lock_guard lock(mu_);
  return queue_.empty() && !running_;
}

std::uint64_t SeatedLane::jobsDone() const {
  std::lock_guard lock(mu_);
  return done_count_;
}

void SeatedLane::drain() {
  for (;;) {
    {
      std::lock_guard lock(mu_);
      if (done_count_ == posted_) return;
    }
    done_->wait();
  }
}

void SeatedLane::loop() {
  seat_->enter();
  for (;;) {
    std::function<void()> job;
    {
      std::lock_guard lock(mu_);
      if (!queue_.empty()) {
        job = std::move(queue_.front());
        queue_.pop_front();
        running_ = true;
      } else if (stop_) {
        break;
      }
    }
    if (!job) {
      work_->wait();
      continue;
    }
    job();
    {
      std::lock_guard lock(mu_);
      running_ = false;
      ++done_count_;
    }
    done_->notify();
  }
  seat_.reset();  // leaves the clock before the thread ends
}

}  // namespace procam::unit
