#include "sched/executive.hpp"

#include "sched/plan_validator.hpp"

#include <algorithm>
#include <array>
#include <random>

#include "sched/simulated_clock.hpp"

namespace procam::sched {

// Per-task state. Counters are atomics written by the one thread that runs the task (the
// real-time thread or the worker) and read by stats() from anywhere.
struct Executive::TaskSlot {
  TaskSpec spec;
  TaskFn fn;
  std::atomic<std::uint64_t> runs{0}, overruns{0}, slips{0}, deferred{0};
  std::atomic<std::int64_t> min_ns{0}, max_ns{0}, total_ns{0};
  RunTimeHistogram
      run_times;  // under collector_mu_: the worker adds, the ring feeds real-time runs
  // Modelled clock: the task's cost percentiles and its own generator (touched by its thread).
  const std::vector<double>* cost = nullptr;
  std::mt19937_64 cost_rng;
  // Worker side only: releases waiting to run. Optional tasks keep just the newest (older ones
  // are deferred); essential tasks queue up to kQueue so that none is dropped.
  static constexpr int kQueue = 8;
  std::array<Release, kQueue> queue{};
  int queued = 0, head = 0;
};

namespace {

constexpr std::uint64_t kFnvPrime = 0x100000001b3ull;

std::uint64_t fnv(std::uint64_t h, std::uint64_t word) {
  for (int i = 0; i < 8; ++i) {
    h ^= (word >> (8 * i)) & 0xff;
    h *= kFnvPrime;
  }
  return h;
}

}  // namespace

Executive::Executive(Clock& clock, ExecutiveConfig config, TriggerSink* triggers,
                     EdgeSource* frame_edges)
    : clock_(clock),
      cfg_(std::move(config)),
      triggers_(triggers),
      edges_(frame_edges),
      grid_(cfg_.epoch, framePeriodForRate(cfg_.unit.frame_rate_hz), cfg_.plan.slots_per_frame),
      lock_(cfg_.lock),
      nominal_period_(framePeriodForRate(cfg_.unit.frame_rate_hz)) {
  for (const auto& spec : cfg_.unit.tasks) {
    auto slot = std::make_unique<TaskSlot>();
    slot->spec = spec;
    if (cfg_.costs != nullptr) {
      slot->cost = cfg_.costs->task(spec.name);
      slot->cost_rng.seed(cfg_.cost_seed * 0x9e3779b97f4a7c15ull + tasks_.size() + 1);
    }
    tasks_.push_back(std::move(slot));
  }
  for (std::size_t i = 0; i < tasks_.size(); ++i)
    if (tasks_[i]->spec.thread == TaskThread::Worker) worker_order_.push_back(i);
  std::stable_sort(worker_order_.begin(), worker_order_.end(), [&](std::size_t a, std::size_t b) {
    return tasks_[a]->spec.priority < tasks_[b]->spec.priority;
  });
}

Executive::~Executive() = default;

std::expected<void, std::string> Executive::bind(const std::string& task, TaskFn fn) {
  for (auto& t : tasks_) {
    if (t->spec.name == task) {
      t->fn = std::move(fn);
      return {};
    }
  }
  std::string known;
  for (const auto& t : tasks_) known += (known.empty() ? "" : ", ") + t->spec.name;
  return std::unexpected("task '" + task + "' is not in the task table (" + known + ")");
}

void Executive::hashRt(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t h = rt_hash_.load(std::memory_order_relaxed);
  h = fnv(fnv(fnv(h, a), b), c);
  rt_hash_.store(h, std::memory_order_relaxed);
}

void Executive::hashWorker(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t h = worker_hash_.load(std::memory_order_relaxed);
  h = fnv(fnv(fnv(h, a), b), c);
  worker_hash_.store(h, std::memory_order_relaxed);
}

void Executive::run(std::int64_t frames) {
  stop_.store(false);
  finishing_.store(false);
  work_ready_ = clock_.makeSignal();
  worker_done_ = clock_.makeSignal();
  auto rt_seat = clock_.reserveSeat(cfg_.injected_latency);
  rt_seat->enter();
  RealtimeSession realtime;
  if (!clock_.simulated()) {
    realtime.apply(cfg_.realtime);
    realtime_warning_ = realtime.warningLine();
  }
  std::unique_ptr<Seat> worker_seat = clock_.reserveSeat(nullptr);
  std::thread worker([&] {
    worker_seat->enter();
    workerLoop();
    worker_done_->notify();
    worker_seat.reset();
  });
  realtimeLoop(frames);
  finishing_.store(true);
  work_ready_->notify();
  worker_done_->wait();
  rt_seat.reset();
  worker.join();
  drainSamples();
}

void Executive::realtimeLoop(std::int64_t frames) {
  std::int64_t f = 0;
  while ((frames < 0 || f < frames) && !stop_.load(std::memory_order_relaxed)) {
    const TimePoint deadline = grid_.frameStart(f);
    TimePoint woke = clock_.now();
    if (deadline > woke) woke = clock_.sleepUntil(deadline);
    samples_.push(Sample{Sample::Wake, 0, (woke - deadline).count()});
    followEdges(f, woke);
    const std::int64_t current = grid_.frameAt(woke);
    if (current > f) {
      const std::int64_t end = frames < 0 ? current : std::min(current, frames);
      skipFrames(f, end);
      f = end;
      if (frames >= 0 && f >= frames) break;
    }
    processFrame(f, woke);
    ++f;
  }
}

void Executive::followEdges(std::int64_t frame, TimePoint now) {
  if (edges_ == nullptr) return;
  TimePoint edge;
  while (edges_->nextEdge(now, &edge)) lock_.addEdge(edge);
  lock_.tick(now);
  lock_state_.store(static_cast<int>(lock_.state()), std::memory_order_relaxed);
  if (!lock_.hasEstimate()) return;
  // Put this frame on the projector frame nearest to where we expected it.
  const std::int64_t n = lock_.frameOf(grid_.frameStart(frame));
  grid_.reanchor(frame, lock_.frameStart(n), lock_.period());
  lock_period_ns_.store(lock_.periodNs(), std::memory_order_relaxed);
  lock_phase_ns_.store(lock_.lastPhaseError().count(), std::memory_order_relaxed);
}

void Executive::skipFrames(std::int64_t from, std::int64_t to) {
  for (std::int64_t f = from; f < to; ++f) {
    frames_skipped_.fetch_add(1, std::memory_order_relaxed);
    // Their triggers are never fired: a pulse now would expose in the wrong slot.
    invalid_skipped_.fetch_add(cfg_.plan.frame(f).triggers.size(), std::memory_order_relaxed);
    hashRt(3, static_cast<std::uint64_t>(f), 0);
  }
}

void Executive::processFrame(std::int64_t frame, TimePoint woke) {
  frames_.fetch_add(1, std::memory_order_relaxed);
  hashRt(1, static_cast<std::uint64_t>(frame), static_cast<std::uint64_t>(toNanos(woke)));
  const TimePoint release = grid_.frameStart(frame);
  releaseTasks(frame, release);
  fireTriggers(frame);
  // Real-time tasks (scanout hand-off) after the frame's triggers, so they never delay one.
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    TaskSlot& t = *tasks_[i];
    if (t.spec.thread != TaskThread::Realtime || frame % t.spec.period_frames != 0) continue;
    runTask(t, i, Release{static_cast<std::uint16_t>(i), frame, release});
    hashRt(4, i, static_cast<std::uint64_t>(toNanos(clock_.now())));
  }
}

void Executive::releaseTasks(std::int64_t frame, TimePoint release) {
  bool any = false;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const TaskSlot& t = *tasks_[i];
    if (t.spec.thread != TaskThread::Worker || frame % t.spec.period_frames != 0) continue;
    if (!releases_.push(Release{static_cast<std::uint16_t>(i), frame, release}))
      tasks_[i]->deferred.fetch_add(1, std::memory_order_relaxed);
    any = true;
  }
  // The worker also drains the statistics ring, so wake it every frame.
  (void)any;
  work_ready_->notify();
}

void Executive::fireTriggers(std::int64_t frame) {
  const FramePlan& fp = cfg_.plan.frame(frame);
  for (const CaptureTrigger& t : fp.triggers) {
    const TimePoint at = grid_.slotStart(frame, t.slot) + t.offset;
    TimePoint woke = clock_.now();
    if (at > woke) {
      woke = clock_.sleepUntil(at);
      samples_.push(Sample{Sample::Wake, 0, (woke - at).count()});
    }
    const auto& cam = cfg_.unit.cameras[static_cast<std::size_t>(t.camera)];
    const Slot& s =
        fp.projectors[static_cast<std::size_t>(t.projector)][static_cast<std::size_t>(t.slot)];
    TriggerEvent ev;
    ev.frame = frame;
    ev.slot = t.slot;
    ev.camera = t.camera;
    ev.projector = t.projector;
    ev.role = s.role;
    ev.pattern = s.index;
    ev.scheduled = at;
    ev.fired = woke;
    ev.exposure = t.exposure;
    ev.valid = woke - at <= triggerSlack(t, grid_.slotDuration(t.slot), cam);
    if (!ev.valid) {
      ev.reason = InvalidReason::LateTrigger;
      invalid_late_.fetch_add(1, std::memory_order_relaxed);
    }
    fired_.fetch_add(1, std::memory_order_relaxed);
    hashRt(2,
           static_cast<std::uint64_t>(frame) * 4096 + static_cast<std::uint64_t>(t.slot) * 64 +
               static_cast<std::uint64_t>(t.camera),
           static_cast<std::uint64_t>(toNanos(woke)) * 2 + (ev.valid ? 1 : 0));
    if (triggers_ != nullptr) triggers_->fire(ev);
  }
}

void Executive::runTask(TaskSlot& t, std::size_t index, const Release& r) {
  const TimePoint start = clock_.now();
  const Nanos period = nominal_period_ * t.spec.period_frames;
  if (start - r.at >= 2 * period) t.slips.fetch_add(1, std::memory_order_relaxed);
  if (t.fn) t.fn(TaskContext{r.frame, r.at, clock_});
  if (t.cost != nullptr)
    chargeModelledTime(
        CostProfile::draw(*t.cost, std::uniform_real_distribution<double>(0.0, 1.0)(t.cost_rng)));
  const Nanos ran = clock_.now() - start;
  const auto runs = t.runs.fetch_add(1, std::memory_order_relaxed);
  if (ran > t.spec.budget) t.overruns.fetch_add(1, std::memory_order_relaxed);
  if (runs == 0 || ran.count() < t.min_ns.load(std::memory_order_relaxed))
    t.min_ns.store(ran.count(), std::memory_order_relaxed);
  if (ran.count() > t.max_ns.load(std::memory_order_relaxed))
    t.max_ns.store(ran.count(), std::memory_order_relaxed);
  t.total_ns.fetch_add(ran.count(), std::memory_order_relaxed);
  if (t.spec.thread == TaskThread::Realtime) {
    samples_.push(Sample{Sample::RealtimeTask, static_cast<std::uint16_t>(index), ran.count()});
  } else {
    std::lock_guard lock(collector_mu_);
    t.run_times.add(ran);
  }
}

void Executive::absorb(const Release& r) {
  TaskSlot& t = *tasks_[r.task];
  if (t.queued == 0) {
    t.head = 0;
    t.queue[0] = r;
    t.queued = 1;
  } else if (!t.spec.essential || t.queued == TaskSlot::kQueue) {
    // Superseded before it started: the newest release replaces the waiting one.
    t.deferred.fetch_add(1, std::memory_order_relaxed);
    t.queue[static_cast<std::size_t>((t.head + t.queued - 1) % TaskSlot::kQueue)] = r;
  } else {
    t.queue[static_cast<std::size_t>((t.head + t.queued) % TaskSlot::kQueue)] = r;
    ++t.queued;
  }
}

void Executive::runWorkerTask(std::size_t index) {
  TaskSlot& t = *tasks_[index];
  const Release r = t.queue[static_cast<std::size_t>(t.head)];
  t.head = (t.head + 1) % TaskSlot::kQueue;
  --t.queued;
  hashWorker(5, index, static_cast<std::uint64_t>(toNanos(clock_.now())));
  runTask(t, index, r);
  hashWorker(6, index, static_cast<std::uint64_t>(toNanos(clock_.now())));
}

void Executive::workerLoop() {
  for (;;) {
    while (auto r = releases_.pop()) absorb(*r);
    bool ran = false;
    for (std::size_t i : worker_order_) {
      if (tasks_[i]->queued > 0) {
        runWorkerTask(i);
        ran = true;
        break;  // re-check releases and priorities after every run
      }
    }
    if (ran) continue;
    drainSamples();
    if (finishing_.load()) {
      bool empty = true;
      while (auto r = releases_.pop()) {
        absorb(*r);
        empty = false;
      }
      if (empty) return;
      continue;
    }
    work_ready_->wait();
  }
}

void Executive::drainSamples() {
  std::lock_guard lock(collector_mu_);
  while (auto s = samples_.pop()) {
    if (s->kind == Sample::Wake) wake_hist_.add(Nanos(s->value_ns));
    if (s->kind == Sample::RealtimeTask) tasks_[s->task]->run_times.add(Nanos(s->value_ns));
  }
}

ExecutiveStats Executive::stats() const {
  ExecutiveStats s;
  {
    std::lock_guard lock(collector_mu_);
    s.wake = wake_hist_;
    for (const auto& t : tasks_)
      s.tasks.push_back(TaskStats{.name = t->spec.name, .run_times = t->run_times});
  }
  s.frames = frames_.load();
  s.frames_skipped = frames_skipped_.load();
  s.triggers = fired_.load();
  s.invalid_late = invalid_late_.load();
  s.invalid_skipped = invalid_skipped_.load();
  s.invalidated = s.invalid_late + s.invalid_skipped;
  s.ring_dropped = samples_.dropped();
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const auto& t = tasks_[i];
    TaskStats& ts = s.tasks[i];
    ts.budget = t->spec.budget;
    ts.runs = t->runs.load();
    ts.overruns = t->overruns.load();
    ts.slips = t->slips.load();
    ts.deferred = t->deferred.load();
    ts.min = Nanos(t->min_ns.load());
    ts.max = Nanos(t->max_ns.load());
    ts.total = Nanos(t->total_ns.load());
  }
  s.lock_state = edges_ ? static_cast<LockState>(lock_state_.load()) : LockState::FreeRunning;
  s.lock_period_ns = lock_period_ns_.load();
  s.lock_phase_error = Nanos(lock_phase_ns_.load());
  s.trace_hash = fnv(rt_hash_.load(), worker_hash_.load());
  return s;
}

}  // namespace procam::sched
