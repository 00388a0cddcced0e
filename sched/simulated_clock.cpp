#include "sched/simulated_clock.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sched/wake_latency.hpp"

namespace procam::sched {

struct SimulatedClock::Participant {
  TimePoint wake_at = TimePoint::max();  // max: waiting for a signal with no deadline
  std::uint64_t order = 0;               // when it began waiting: breaks ties deterministically
  WakeLatency* latency = nullptr;
  std::condition_variable cv;
  bool entered = false;
  // Charged mode, touched by the participant's own thread only: whether it holds the baton, when
  // (unit time) its current run began and its thread's CPU time then.
  bool running = false;
  std::int64_t run_start_ns = 0, cpu_start_ns = 0, wall_start_ns = 0;
  // What the charge scopes took off (uncharged work) or put on (wall-charged work) this run, the
  // runs begun so far (a scope that spans a wait counts from the last one) and the scope depth.
  std::int64_t adjust_ns = 0;
  mutable std::int64_t reads = 0;  // this run's readings of the thread's CPU clock
  // The latest time read this run: a reading cheaper than the median read cost must not make
  // the thread's clock go back.
  mutable std::int64_t last_local_ns = 0;
  std::uint64_t runs = 0;
  int scope_depth = 0;
  // The earliest it may resume: the end of what it computed before it waited (a notification
  // stamped earlier does not send it back in time).
  std::int64_t ready_ns = 0;
};

namespace {

// The participant of the calling thread, per clock. A thread sits on at most one simulated clock.
thread_local SimulatedClock* tl_clock = nullptr;
thread_local SimulatedClock::Participant* tl_participant = nullptr;

std::int64_t nanosOf(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
std::int64_t threadCpuNanos() {
  return nanosOf(CLOCK_THREAD_CPUTIME_ID);
}

// What one reading of the thread's CPU clock costs the reading thread (a system call: about a
// microsecond on this project's VM, several on a sandboxed CI host; more than many a task's work),
// measured once and taken off every charged reading, so that charging is not charged. The mean
// over readings spanning at least 2 ms of the thread's time, not the median of neighbouring
// readings' differences: where the clock ticks coarser than one reading (some hosts update a
// thread's time only now and then) most differences read 0 and a median would compensate nothing.
std::int64_t cpuReadCostNs() {
  static const std::int64_t cost = [] {
    constexpr std::int64_t kSpanNs = 2'000'000;
    constexpr std::int64_t kMaxReadings = 1'000'000;
    // Counted from one tick of the thread's clock to another, so a coarse clock measures whole
    // ticks.
    const std::int64_t before = threadCpuNanos();
    std::int64_t first = before;
    while (first == before) first = threadCpuNanos();
    std::int64_t last = first;
    std::int64_t readings = 0;
    while (last - first < kSpanNs && readings < kMaxReadings) {
      last = threadCpuNanos();
      ++readings;
    }
    return readings > 0 ? (last - first) / readings : 0;
  }();
  return cost;
}
std::int64_t wallNanos() {
  return nanosOf(CLOCK_MONOTONIC);
}

std::int64_t scaled(std::int64_t ns, double scale) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(ns) * scale));
}

// Opens a charge scope on the calling thread: true when it is the outermost scope of a thread
// that runs on a charged clock (the one that counts).
bool openScope() {
  SimulatedClock::Participant* p = tl_participant;
  if (p == nullptr) return false;
  return p->scope_depth++ == 0 && p->running && tl_clock->options().cost == ClockCost::Charged;
}

void closeScope() {
  if (tl_participant != nullptr && tl_participant->scope_depth > 0) --tl_participant->scope_depth;
}

}  // namespace

class SimSeat final : public Seat {
 public:
  SimSeat(SimulatedClock& clock, WakeLatency* latency) : clock_(clock) {
    participant_.latency = latency;
    std::lock_guard lock(clock_.mu_);
    clock_.attach(&participant_);
  }
  ~SimSeat() override {
    std::lock_guard lock(clock_.mu_);
    clock_.detach(&participant_);
    if (tl_participant == &participant_) {
      tl_participant = nullptr;
      tl_clock = nullptr;
    }
  }
  void enter() override {
    std::unique_lock lock(clock_.mu_);
    if (tl_clock != nullptr && tl_clock != &clock_) {
      std::fprintf(stderr, "SimulatedClock: a thread may sit on one simulated clock only\n");
      std::abort();
    }
    tl_clock = &clock_;
    tl_participant = &participant_;
    participant_.entered = true;
    if (clock_.holder_ == nullptr) clock_.passBaton();
    clock_.awaitBaton(lock, &participant_);
    clock_.beginRun(&participant_);
  }

 private:
  SimulatedClock& clock_;
  SimulatedClock::Participant participant_;
};

class SimSignal final : public Signal {
 public:
  explicit SimSignal(SimulatedClock& clock) : clock_(clock) {}

  void notify() override {
    std::lock_guard lock(clock_.mu_);
    notified_ = true;
    if (waiter_ != nullptr) clock_.markRunnable(waiter_, clock_.now());
    // A notifier outside the lockstep (a device thread) may find every participant idle.
    if (clock_.holder_ == nullptr) clock_.passBaton();
  }

  bool waitUntil(TimePoint deadline) override {
    SimulatedClock::Participant* p = clock_.current();
    if (p == nullptr) return transientWait(deadline);
    std::unique_lock lock(clock_.mu_);
    if (!notified_) {
      waiter_ = p;
      p->ready_ns = clock_.localNanos(*p);
      // Charged: not before the end of its own computation. Free: the deadline as given (a past
      // one makes it the earliest waiter, as it always has).
      p->wake_at = clock_.options_.cost != ClockCost::Free
                       ? std::max(deadline, atNanos(p->ready_ns))
                       : deadline;
      p->order = clock_.order_++;
      p->running = false;
      clock_.passBaton();
      clock_.awaitBaton(lock, p);
      clock_.beginRun(p);
      waiter_ = nullptr;
    }
    const bool got = notified_;
    notified_ = false;
    return got;
  }

  void wait() override { waitUntil(TimePoint::max()); }

 private:
  bool transientWait(TimePoint deadline) {
    SimSeat seat(clock_, nullptr);
    seat.enter();
    return waitUntil(deadline);
  }

  SimulatedClock& clock_;
  SimulatedClock::Participant* waiter_ = nullptr;
  bool notified_ = false;
};

SimulatedClock::SimulatedClock(TimePoint start, SimulatedClockOptions options)
    : options_(options), now_ns_(toNanos(start)) {}

TimePoint SimulatedClock::now() const {
  if (options_.cost != ClockCost::Free)
    if (const Participant* p = current(); p != nullptr && p->running)
      return atNanos(localNanos(*p));
  return atNanos(now_ns_.load(std::memory_order_acquire));
}

std::int64_t SimulatedClock::localNanos(const Participant& p) const {
  if (options_.cost == ClockCost::Free || !p.running)
    return now_ns_.load(std::memory_order_acquire);
  if (options_.cost == ClockCost::Modelled) return p.run_start_ns + p.adjust_ns;
  ++p.reads;
  const std::int64_t local =
      p.run_start_ns +
      scaled(threadCpuNanos() - p.cpu_start_ns - p.reads * cpuReadCostNs(), options_.cpu_scale) +
      p.adjust_ns;
  p.last_local_ns = std::max(p.last_local_ns, local);
  return p.last_local_ns;
}

void SimulatedClock::beginRun(Participant* p) {
  if (options_.cost == ClockCost::Free) return;
  p->run_start_ns = std::max(now_ns_.load(std::memory_order_relaxed), p->ready_ns);
  if (options_.cost == ClockCost::Charged) cpuReadCostNs();  // measured before any run counts
  p->cpu_start_ns = threadCpuNanos();
  p->wall_start_ns = wallNanos();
  p->adjust_ns = 0;
  p->reads = 0;
  p->last_local_ns = p->run_start_ns;
  ++p->runs;
  p->running = true;
}

SimulatedClock::~SimulatedClock() {
  std::lock_guard lock(mu_);
  if (!participants_.empty()) {
    std::fprintf(stderr, "SimulatedClock destroyed with %zu threads still seated\n",
                 participants_.size());
    std::abort();
  }
}

SimulatedClock::Participant* SimulatedClock::current() const {
  return tl_clock == this ? tl_participant : nullptr;
}

void SimulatedClock::attach(Participant* p) {
  p->wake_at = now();  // charged: the reserving thread's own time
  p->ready_ns = toNanos(p->wake_at);
  p->order = order_++;
  participants_.push_back(p);
}

void SimulatedClock::detach(Participant* p) {
  participants_.erase(std::remove(participants_.begin(), participants_.end(), p),
                      participants_.end());
  if (holder_ == p) {
    holder_ = nullptr;
    passBaton();
  }
}

void SimulatedClock::markRunnable(Participant* p, TimePoint at) {
  at = std::max(at, atNanos(p->ready_ns));
  if (at < p->wake_at) {
    p->wake_at = at;
    p->order = order_++;
  }
}

void SimulatedClock::passBaton() {
  Participant* next = nullptr;
  for (Participant* p : participants_) {
    if (p == holder_) continue;  // the caller has already set its own wake time
    if (next == nullptr || p->wake_at < next->wake_at ||
        (p->wake_at == next->wake_at && p->order < next->order))
      next = p;
  }
  if (holder_ != nullptr && (next == nullptr || holder_->wake_at < next->wake_at ||
                             (holder_->wake_at == next->wake_at && holder_->order < next->order)))
    next = holder_;
  if (next == nullptr || next->wake_at == TimePoint::max()) {
    holder_ = nullptr;  // everyone waits for a signal: time stands still until one comes
    return;
  }
  if (toNanos(next->wake_at) > now_ns_.load(std::memory_order_relaxed))
    now_ns_.store(toNanos(next->wake_at), std::memory_order_release);
  holder_ = next;
  next->wake_at = TimePoint::max();
  if (next->entered) next->cv.notify_one();
}

void SimulatedClock::awaitBaton(std::unique_lock<std::mutex>& lock, Participant* p) {
  p->cv.wait(lock, [&] { return holder_ == p; });
}

TimePoint SimulatedClock::sleepUntil(TimePoint deadline) {
  Participant* p = current();
  if (p == nullptr) {
    // A thread that never took a seat sits for this one wait only.
    SimSeat seat(*this, nullptr);
    seat.enter();
    return sleepUntil(deadline);
  }
  std::unique_lock lock(mu_);
  waits_.fetch_add(1, std::memory_order_relaxed);
  // Like clock_nanosleep with an absolute deadline already past: back at once, no latency (in
  // charged mode this is a thread that computed past its deadline: it is late).
  const TimePoint at = now();
  if (deadline <= at) return at;
  p->ready_ns = toNanos(at);
  p->wake_at = p->latency ? deadline + p->latency->next() : deadline;
  p->order = order_++;
  p->running = false;
  passBaton();
  awaitBaton(lock, p);
  beginRun(p);
  return now();
}

std::unique_ptr<Signal> SimulatedClock::makeSignal() {
  return std::make_unique<SimSignal>(*this);
}

std::unique_ptr<Seat> SimulatedClock::reserveSeat(WakeLatency* latency) {
  return std::make_unique<SimSeat>(*this, latency);
}

}  // namespace procam::sched

namespace procam::sched {

UnchargedScope::UnchargedScope() {
  if (!openScope()) return;
  p_ = tl_participant;
  run_ = p_->runs;
  cpu0_ = threadCpuNanos();
}

UnchargedScope::~UnchargedScope() {
  closeScope();
  if (p_ == nullptr || !p_->running) return;
  const std::int64_t from = p_->runs == run_ ? cpu0_ : p_->cpu_start_ns;
  // Everything between the two readings, and the halves of both outside it.
  p_->adjust_ns -= scaled(threadCpuNanos() - from + cpuReadCostNs(), tl_clock->options().cpu_scale);
}

WallChargedScope::WallChargedScope() {
  if (!openScope()) return;
  p_ = tl_participant;
  clock_ = tl_clock;
  run_ = p_->runs;
  cpu0_ = threadCpuNanos();
  wall0_ = wallNanos();
}

WallChargedScope::~WallChargedScope() {
  closeScope();
  if (p_ == nullptr || !p_->running) return;
  const bool same_run = p_->runs == run_;
  const std::int64_t cpu_from = same_run ? cpu0_ : p_->cpu_start_ns;
  const std::int64_t wall_from = same_run ? wall0_ : p_->wall_start_ns;
  const auto& o = clock_->options();
  p_->adjust_ns += scaled(wallNanos() - wall_from, o.gpu_scale) -
                   scaled(threadCpuNanos() - cpu_from, o.cpu_scale);
}

void chargeModelledTime(Nanos cost) {
  SimulatedClock::Participant* p = tl_participant;
  if (p == nullptr || tl_clock == nullptr || !p->running ||
      tl_clock->options().cost != ClockCost::Modelled || cost <= Nanos(0))
    return;
  p->adjust_ns += cost.count();
}

}  // namespace procam::sched
