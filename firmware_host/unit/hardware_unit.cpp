// Running a hardware unit: the executive with the unit's task table on the opened devices
// (capture, present hand-off, diagnostics), and the unit's counters.
#include <algorithm>
#include <string>

#include "firmware_host/unit/controller_recovery.hpp"
#include "firmware_host/unit/hardware_unit_impl.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

// Capture runs with fired triggers but no frame before a camera counts as stalled (as SimUnit).
constexpr int kStallRuns = 3;

}  // namespace

HardwareUnit::HardwareUnit(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HardwareUnit::~HardwareUnit() {
  // Nothing is left to tell of a stop that fails here: the devices close with the unit.
  for (auto& c : impl_->cams)
    if (c.driver) (void)c.driver->stop();
  for (auto& r : impl_->controllers)
    if (r.driver) (void)r.driver->stop();
}

std::expected<void, std::string> HardwareUnit::run(std::int64_t frames, const RunHooks& hooks) {
  // The unit's cycle rotated so that the executive's frame 0 is the unit's next frame.
  sched::SlotPlan p = impl_->plan;
  const auto n = static_cast<std::int64_t>(p.frames.size());
  std::rotate(p.frames.begin(), p.frames.begin() + impl_->next_frame % n, p.frames.end());
  return impl_->execute(p, frames, hooks);
}

void HardwareUnit::requestStop() {
  impl_->stop.store(true, std::memory_order_relaxed);
}

std::expected<void, std::string> HardwareUnit::Impl::execute(const sched::SlotPlan& p,
                                                             std::int64_t frames,
                                                             const RunHooks& run_hooks) {
  if (frames < 1)
    return std::unexpected("run: " + std::to_string(frames) + " frames: expected at least 1");
  stop.store(false, std::memory_order_relaxed);
  const std::int64_t base = next_frame;
  const Nanos period = sched::framePeriodForRate(unit.timing.frame_rate_hz);
  sched::ExecutiveConfig ec;
  ec.unit = unit.timing;
  ec.plan = p;
  ec.lock = unit.lock;
  ec.realtime = unit.realtime;
  // As SimUnit: the first run starts on the nominal grid two frames from now (the lock pulls it
  // onto the projector's edges); later runs continue on the last run's locked grid.
  const std::int64_t now = sched::toNanos(clock->now());
  ec.epoch = sched::atNanos((now / period.count() + 2) * period.count());
  if (carried_grid) ec.epoch = carried_grid->frameStart(carried_grid->frameAt(clock->now()) + 2);
  // Edges queued while no run was listening are older than any frame of this run.
  sched::TimePoint stale{};
  while (edges->nextEdge(clock->now(), &stale)) {
  }
  const std::uint64_t edges_before = edges->edges();

  sched::Executive executive(*clock, ec, sink.get(), edges.get());
  hooks = &run_hooks;
  marks.clear();
  FrameSource source = run_hooks.frame_source;
  if (!source)
    source = [this](const FrameRequest& r) -> cv::Mat {
      auto m = composer->compose(r.projector, *r.slots);
      return m ? *m : cv::Mat();
    };
  TaskBinder binder(executive);
  binder.bind(tasks.capture, [this, base](const sched::TaskContext&) { captureTask(base); });
  binder.bind(tasks.present, [&, base](const sched::TaskContext& ctx) {
    presentTask(executive, p, ctx.frame, base);
  });
  if (tasks.diagnostics)
    binder.bind("diagnostics", [this](const sched::TaskContext&) { diagnosticsTask(); });
  if (run_hooks.on_render && !tasks.render.empty())
    binder.bind(tasks.render, RenderTask(run_hooks.on_render, p, base, period));
  if (!binder.error().empty()) {
    hooks = nullptr;
    return std::unexpected("run: " + binder.error());
  }
  for (auto& s : scanouts) s->start(source);
  executive.run(frames);
  for (auto& s : scanouts) s->stop();
  // The last frames' captures arrive after the last capture run: wait out the slowest camera's
  // trigger-to-frame time and collect them, so nothing is left for the next run.
  Nanos tail{2'000'000};
  for (const auto& t : unit.timing.cameras)
    tail = std::max(tail, t.trigger_latency_max + t.exposure + t.readout + Nanos(2'000'000));
  clock->sleepUntil(clock->now() + tail);
  captureTask(base);
  for (auto& c : cams) c.matcher->expire(clock->now() + Nanos(1'000'000'000), Nanos(0));

  const sched::ExecutiveStats es = executive.stats();
  if (es.lock_state == sched::LockState::Locked) carried_grid = executive.grid();
  realtime_warning = executive.realtimeWarning();
  hooks = nullptr;
  st.frames += es.frames + es.frames_skipped;
  st.runs += 1;
  st.triggers += es.triggers;
  st.triggers_late += es.invalid_late;
  st.triggers_skipped += es.invalid_skipped;
  st.frames_skipped += es.frames_skipped;
  st.trace_hash = es.trace_hash ^ (st.trace_hash * 0x100000001b3ull);
  st.last_run = es;
  hc.frame_edges += edges->edges() - edges_before;
  next_frame = base + frames;
  return {};
}

void HardwareUnit::Impl::captureTask(std::int64_t base) {
  sched::TriggerEvent ev;
  while (sink && sink->nextFired(&ev)) {  // no sink: a unit without cameras
    if (ev.camera < 0 || static_cast<std::size_t>(ev.camera) >= cams.size()) continue;
    CameraRig& cam = cams[static_cast<std::size_t>(ev.camera)];
    cam.matcher->addTrigger(ev);
    ++cam.fired_pending;
  }
  for (std::size_t c = 0; c < cams.size(); ++c) {
    CameraRig& cam = cams[c];
    bool got = false;
    while (true) {
      auto f = cam.driver->dequeue(Nanos(0));
      if (!f) {
        ++hc.camera_errors;
        hc.last_error = "camera " + unit.cameras[c].name + ": " + f.error().message;
        break;
      }
      if (!f->has_value()) break;
      got = true;
      deliver(cam, static_cast<int>(c), **f, base);
      if (auto r = cam.driver->release(**f); !r) {
        ++hc.camera_errors;
        hc.last_error = "camera " + unit.cameras[c].name + ": " + r.error().message;
      }
    }
    cam.matcher->expire(clock->now(), Nanos(0));
    // A camera that had triggers but gave nothing for several runs has stalled: restart its
    // stream (what the daemon can do without a restart).
    if (got) {
      cam.dry_runs = 0;
      cam.fired_pending = 0;
      if (cam.stalled) {
        cam.stalled = false;
        ++st.camera_recoveries;
      }
    } else if (cam.fired_pending > 0 && ++cam.dry_runs >= kStallRuns && !cam.stalled) {
      cam.stalled = true;
      ++st.camera_stalls;
      // A stop that fails leaves the stream as it was; the start that follows reports it.
      if (auto r = cam.driver->stop(); !r) {
        ++hc.camera_errors;
        hc.last_error = "camera " + unit.cameras[c].name + ": " + r.error().message;
      }
      if (auto r = cam.driver->start(); !r) {
        ++hc.camera_errors;
        hc.last_error = "camera " + unit.cameras[c].name + ": " + r.error().message;
      }
      ++st.camera_restarts;
    }
  }
}

void HardwareUnit::Impl::deliver(CameraRig& cam, int index, const drivers::CapturedFrame& frame,
                                 std::int64_t base) {
  const drivers::MatchResult m = cam.matcher->match(frame);
  MatchedCapture mc = toMatchedCapture(index, m, frame, cam.exposure, base, marks);
  countCapture(mc, m, st);
  if (opt.keep_images) {
    const int type = frame.format == drivers::PixelFormat::Y16    ? CV_16UC1
                     : frame.format == drivers::PixelFormat::Yuyv ? CV_8UC2
                                                                  : CV_8UC1;
    const cv::Mat view(static_cast<int>(frame.height), static_cast<int>(frame.width), type,
                       const_cast<std::uint8_t*>(frame.data.data()), frame.stride);
    mc.image = view.clone();
  }
  if (hooks != nullptr && hooks->on_capture) hooks->on_capture(mc);
}

void HardwareUnit::Impl::presentTask(sched::Executive& executive, const sched::SlotPlan& p,
                                     std::int64_t f, std::int64_t base) {
  // The lock state this frame's triggers were placed with (this task runs after them).
  marks.mark(f, executive.lockState() == sched::LockState::Locked);
  const sched::FramePlan& next = p.frame(f + 1);
  const sched::TimePoint start = executive.grid().frameStart(f + 1);
  for (std::size_t j = 0; j < scanouts.size(); ++j)
    scanouts[j]->publish(
        FrameRequest{static_cast<int>(j), base + f + 1, &next.projectors[j], start});
  if (stop.load(std::memory_order_relaxed)) executive.requestStop();
}

void HardwareUnit::Impl::diagnosticsTask() {
  const ControllerSequence sequence{plan, unit, sequence_timing};
  for (std::size_t j = 0; j < controllers.size(); ++j) {
    ControllerRig& r = controllers[j];
    if (r.driver) pollController(*r.driver, r.lost, static_cast<int>(j), sequence, st);
  }
  if (hooks != nullptr && hooks->on_diagnostics) hooks->on_diagnostics(snapshot());
}

UnitStats HardwareUnit::Impl::snapshot() const {
  UnitStats s = st;
  for (const auto& c : cams) {
    s.missed_triggers += c.matcher->counters().missed;
    s.sequence_drops += c.matcher->counters().sequence_drops;
  }
  for (const auto& r : controllers)
    if (r.driver) s.controller_reconnects += r.driver->counters().reconnects;
  for (const auto& h : scanouts) {
    const ScanoutCounters c = h->counters();
    s.presents += c.presented;
    // The projector kept its last frame: the source had none, the request came too late, or
    // the hand-off was busy. All three are display frames missed.
    s.present_repeats += c.repeated + c.superseded + c.busy;
  }
  return s;
}

UnitStats HardwareUnit::stats() const {
  return impl_->snapshot();
}

HardwareCounters HardwareUnit::counters() const {
  HardwareCounters c = impl_->hc;
  if (impl_->edges) c.edge_errors = impl_->edges->errors();
  if (impl_->sink) {
    const auto g = impl_->sink->counters();
    c.trigger_pulses = g.pulses;
    c.trigger_write_errors = g.write_errors;
  }
  for (const auto& h : impl_->scanouts) {
    const ScanoutCounters s = h->counters();
    c.present_superseded += s.superseded;
    c.present_busy += s.busy;
    c.scanout_errors += s.errors;
    if (!s.last_error.empty()) c.last_error = s.last_error;
  }
  return c;
}

std::string HardwareCounters::report() const {
  std::string r = "hardware devices:\n";
  auto line = [&](const char* what, std::uint64_t v) {
    r += "  ";
    r += what;
    r += ": " + std::to_string(v) + "\n";
  };
  line("frame-start edges", frame_edges);
  line("edge read errors", edge_errors);
  line("trigger pulses", trigger_pulses);
  line("trigger write errors", trigger_write_errors);
  line("present requests superseded", present_superseded);
  line("present hand-off busy", present_busy);
  line("scanout errors", scanout_errors);
  line("camera errors", camera_errors);
  if (!last_error.empty()) r += "  last error: " + last_error + "\n";
  return r;
}

const hw::UnitDescription& HardwareUnit::unit() const {
  return impl_->unit;
}
const sched::SlotPlan& HardwareUnit::plan() const {
  return impl_->plan;
}
CpuFrameComposer& HardwareUnit::composer() {
  return *impl_->composer;
}
std::int64_t HardwareUnit::nextFrame() const {
  return impl_->next_frame;
}
int HardwareUnit::edgeProjector() const {
  return impl_->edge_projector;
}
std::vector<std::string> HardwareUnit::devices() const {
  return impl_->device_lines;
}
std::string HardwareUnit::realtimeWarning() const {
  return impl_->realtime_warning;
}

}  // namespace procam::unit
