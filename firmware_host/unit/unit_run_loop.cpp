#include "firmware_host/unit/unit_run_loop.hpp"

#include <algorithm>
#include <utility>

#include <opencv2/core.hpp>

#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/unit_task_table.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

// Capture runs with fired triggers but no frame before a camera counts as stalled.
constexpr int kStallRuns = 3;

std::uint64_t fnv(std::uint64_t h, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) {
    h ^= (v >> (8 * i)) & 0xffu;
    h *= 0x100000001b3ull;
  }
  return h;
}

int imageType(drivers::PixelFormat format) {
  switch (format) {
    case drivers::PixelFormat::Y16:
      return CV_16UC1;
    case drivers::PixelFormat::Yuyv:
      return CV_8UC2;
    default:
      return CV_8UC1;
  }
}

}  // namespace

UnitRunLoop::UnitRunLoop(const hw::UnitDescription& unit, sched::Clock& clock,
                         UnitRunDevices& devices, CpuFrameComposer& composer,
                         UnitRunOptions options)
    : unit_(unit), clock_(clock), devices_(devices), composer_(composer), opt_(options) {}

std::expected<void, std::string> UnitRunLoop::execute(const sched::SlotPlan& p, std::int64_t frames,
                                                      const RunHooks& run_hooks) {
  if (frames < 1)
    return std::unexpected("run: " + std::to_string(frames) + " frames: expected at least 1");
  stopped_early_ = false;
  {
    std::lock_guard lock(failure_mu_);
    failure_.clear();
    failed_.store(false, std::memory_order_relaxed);
  }
  const std::int64_t base = next_frame_;
  const Nanos period = sched::framePeriodForRate(unit_.timing.frame_rate_hz);
  FrameSource source = run_hooks.frame_source;
  if (!source)
    source = [this](const FrameRequest& r) -> cv::Mat {
      auto m = composer_.compose(r.projector, *r.slots);
      if (!m) {
        fail(m.error());
        return {};
      }
      return *m;
    };
  auto task_names = unitTaskNames(unit_);
  if (!task_names) return std::unexpected(task_names.error());
  auto edges = devices_.beginRun(base, source);
  if (!edges) return std::unexpected(edges.error());

  sched::ExecutiveConfig ec;
  ec.unit = unit_.timing;
  ec.plan = p;
  ec.lock = unit_.lock;
  ec.realtime = unit_.realtime;
  ec.injected_latency = opt_.injected_latency;
  ec.costs = opt_.costs;
  ec.cost_seed = opt_.cost_seed + static_cast<std::uint64_t>(st_.runs);
  // The first run starts on the unit's nominal grid two frames from now: the daemon does not know
  // the projectors' phase until the frame lock has their edges (when the lock then pulls the
  // grid back, that frame's triggers fire late and are tagged so). Later runs go on on the last
  // run's locked grid, as a daemon changing modes keeps its frame timing.
  const std::int64_t now = sched::toNanos(clock_.now());
  ec.epoch = sched::atNanos((now / period.count() + 2) * period.count());
  if (carried_grid_) ec.epoch = carried_grid_->frameStart(carried_grid_->frameAt(clock_.now()) + 2);

  sched::Executive executive(clock_, ec, sink_, *edges);
  TaskBinder binder(executive);
  binder.bind(task_names->capture, [this, base](const sched::TaskContext&) { captureTask(base); });
  binder.bind(task_names->present, [&, base](const sched::TaskContext& ctx) {
    presentTask(executive, p, ctx.frame, base, source);
  });
  if (task_names->diagnostics)
    binder.bind("diagnostics", [this](const sched::TaskContext&) { diagnosticsTask(); });
  if (task_names->decode && run_hooks.on_decode) {
    sched::Nanos budget{0};
    for (const sched::TaskSpec& t : ec.unit.tasks)
      if (t.name == "decode") budget = t.budget;
    binder.bind("decode", [&run_hooks, budget](const sched::TaskContext& ctx) {
      run_hooks.on_decode(unit::DecodeRun{&ctx.clock, ctx.clock.now() + budget});
    });
  }
  if (run_hooks.on_render && !task_names->render.empty())
    binder.bind(task_names->render, RenderTask(run_hooks.on_render, p, base, period));
  if (!binder.error().empty()) {
    devices_.endRun(st_);
    return std::unexpected("run: " + binder.error());
  }
  hooks_ = &run_hooks;
  marks_.clear();
  exec_.store(&executive, std::memory_order_release);
  executive.run(frames);
  exec_.store(nullptr, std::memory_order_release);
  devices_.endRun(st_);

  // What the last frames' triggers made arrives after the last capture run: wait out the slowest
  // camera's trigger-to-frame time and collect it, so nothing is left for the next run (whose
  // frames count from 0 again).
  Nanos tail{2'000'000};
  for (const auto& t : unit_.timing.cameras)
    tail = std::max(tail, t.trigger_latency_max + t.exposure + t.readout + Nanos(2'000'000));
  clock_.sleepUntil(clock_.now() + tail);
  captureTask(base);
  for (auto& c : cams_) c.matcher->expire(clock_.now() + Nanos(1'000'000'000), Nanos(0));
  hooks_ = nullptr;

  const sched::ExecutiveStats es = executive.stats();
  if (es.lock_state == sched::LockState::Locked) carried_grid_ = executive.grid();
  realtime_warning_ = executive.realtimeWarning();
  st_.frames += es.frames + es.frames_skipped;
  st_.runs += 1;
  st_.triggers += es.triggers;
  st_.triggers_late += es.invalid_late;
  st_.triggers_skipped += es.invalid_skipped;
  st_.frames_skipped += es.frames_skipped;
  st_.trace_hash = fnv(st_.trace_hash, es.trace_hash);
  st_.last_run = es;
  next_frame_ = base + (stopped_early_ ? es.frames + es.frames_skipped : frames);
  if (const std::string& f = devices_.failure(); !f.empty()) return std::unexpected(f);
  std::lock_guard lock(failure_mu_);
  if (!failure_.empty()) return std::unexpected(failure_);
  return {};
}

void UnitRunLoop::captureTask(std::int64_t base) {
  sched::TriggerEvent ev;
  while (sink_ != nullptr && sink_->nextFired(&ev)) {
    if (ev.camera < 0 || static_cast<std::size_t>(ev.camera) >= cams_.size()) continue;
    RunCamera& cam = cams_[static_cast<std::size_t>(ev.camera)];
    cam.matcher->addTrigger(ev);
    ++cam.fired_pending;
  }
  for (std::size_t c = 0; c < cams_.size(); ++c) {
    RunCamera& cam = cams_[c];
    if (cam.driver == nullptr) continue;
    if (cam.service) cam.service();
    bool got = false;
    while (true) {
      auto f = cam.driver->dequeue(Nanos(0));
      if (!f) {
        cameraError(cam, f.error().message);
        break;
      }
      if (!f->has_value()) break;
      got = true;
      deliver(cam, static_cast<int>(c), **f, base);
      if (auto r = cam.driver->release(**f); !r) cameraError(cam, r.error().message);
    }
    cam.matcher->expire(clock_.now(), Nanos(0));
    // A camera that had triggers but gave nothing for several runs has stalled: restart its
    // stream (what the daemon can do without a restart); it counts as back with its next frame.
    if (got) {
      cam.dry_runs = 0;
      cam.fired_pending = 0;
      if (cam.stalled) {
        cam.stalled = false;
        ++st_.camera_recoveries;
      }
    } else if (cam.fired_pending > 0 && ++cam.dry_runs >= kStallRuns && !cam.stalled) {
      cam.stalled = true;
      ++st_.camera_stalls;
      // A stop that fails leaves the stream as it was; the start after it says whether it runs.
      if (auto r = cam.driver->stop(); !r) cameraError(cam, r.error().message);
      if (auto r = cam.driver->start(); !r) cameraError(cam, r.error().message);
      ++st_.camera_restarts;
    }
  }
}

void UnitRunLoop::deliver(RunCamera& cam, int index, const drivers::CapturedFrame& frame,
                          std::int64_t base) {
  const drivers::MatchResult m = cam.matcher->match(frame);
  MatchedCapture mc = toMatchedCapture(index, m, frame, cam.exposure, base, marks_);
  countCapture(mc, m, st_);
  // The trace: every capture's outcome and timestamp (and pixels), so two runs with the same
  // seed are the same run only if they saw the same frames.
  std::uint64_t h =
      fnv(st_.trace_hash, static_cast<std::uint64_t>(mc.frame) * 16 +
                              static_cast<std::uint64_t>(index) * 2 + (mc.valid ? 1 : 0));
  h = fnv(h, static_cast<std::uint64_t>(sched::toNanos(frame.timestamp)));
  if (opt_.keep_images) {
    const cv::Mat view(static_cast<int>(frame.height), static_cast<int>(frame.width),
                       imageType(frame.format), const_cast<std::uint8_t*>(frame.data.data()),
                       frame.stride);
    mc.image = view.clone();
    h = fnv(h, static_cast<std::uint64_t>(cv::sum(mc.image)[0]));
  }
  st_.trace_hash = h;
  if (hooks_ != nullptr && hooks_->on_capture) hooks_->on_capture(mc);
}

void UnitRunLoop::presentTask(sched::Executive& executive, const sched::SlotPlan& p, std::int64_t f,
                              std::int64_t base, const FrameSource& source) {
  // The lock state this frame's triggers were placed with (the lock follows edges at the frame
  // start, before the triggers; this task runs after them).
  marks_.mark(f, executive.lockState() == sched::LockState::Locked);
  devices_.present(base + f, p.frame(f + 1), executive.grid().frameStart(f + 1), source, st_);
  if (failed_.load(std::memory_order_relaxed) || !devices_.failure().empty())
    executive.requestStop();
  const bool hook_stop = hooks_ != nullptr && hooks_->stop && hooks_->stop();
  if (stop_asked_.exchange(false, std::memory_order_relaxed) || hook_stop) {
    stopped_early_ = true;
    executive.requestStop();
  }
}

void UnitRunLoop::diagnosticsTask() {
  devices_.pollControllers(st_);
  if (hooks_ != nullptr && hooks_->on_diagnostics) hooks_->on_diagnostics(stats());
}

void UnitRunLoop::fail(std::string message) {
  std::lock_guard lock(failure_mu_);
  if (failure_.empty()) failure_ = std::move(message);
  failed_.store(true, std::memory_order_relaxed);
}

void UnitRunLoop::cameraError(const RunCamera& cam, const std::string& message) {
  ++camera_errors_.count;
  camera_errors_.last = "camera " + cam.name + ": " + message;
}

UnitStats UnitRunLoop::stats() const {
  UnitStats s = st_;
  for (const auto& c : cams_) {
    s.missed_triggers += c.matcher->counters().missed;
    s.sequence_drops += c.matcher->counters().sequence_drops;
  }
  devices_.addCounters(s);
  return s;
}

std::optional<sched::ExecutiveStats> UnitRunLoop::runStats() const {
  const sched::Executive* e = exec_.load(std::memory_order_acquire);
  if (e == nullptr) return std::nullopt;
  return e->stats();
}

}  // namespace procam::unit
