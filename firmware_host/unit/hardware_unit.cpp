// Running a hardware unit: the executive with the unit's task table on the opened devices
// (capture, present hand-off, diagnostics), and the unit's counters.
#include <algorithm>
#include <string>

#include "firmware_host/unit/controller_recovery.hpp"
#include "firmware_host/unit/hardware_unit_impl.hpp"

namespace procam::unit {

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
  std::rotate(p.frames.begin(), p.frames.begin() + impl_->loop->nextFrame() % n, p.frames.end());
  return impl_->loop->execute(p, frames, hooks);
}

void HardwareUnit::requestStop() {
  impl_->loop->requestStop();
}

void HardwareUnit::Impl::connectLoop() {
  loop = std::make_unique<UnitRunLoop>(unit, *clock, *this, *composer,
                                       UnitRunOptions{opt.keep_images, nullptr, nullptr, 1});
  for (std::size_t c = 0; c < cams.size(); ++c) {
    RunCamera rc;
    rc.name = unit.cameras[c].name;
    rc.driver = cams[c].driver.get();
    rc.matcher = cams[c].matcher.get();
    rc.exposure = cams[c].exposure;
    loop->cameras().push_back(std::move(rc));
  }
  loop->setTriggerSink(sink.get());
}

std::expected<sched::EdgeSource*, std::string> HardwareUnit::Impl::beginRun(
    std::int64_t, const FrameSource& source) {
  // Edges queued while no run was listening are older than any frame of this run.
  sched::TimePoint stale{};
  while (edges->nextEdge(clock->now(), &stale)) {
  }
  edges_before = edges->edges();
  for (auto& s : scanouts) s->start(source);
  return edges.get();
}

void HardwareUnit::Impl::present(std::int64_t u, const sched::FramePlan& next,
                                 sched::TimePoint start, const FrameSource&, UnitStats&) {
  for (std::size_t j = 0; j < scanouts.size(); ++j)
    scanouts[j]->publish(FrameRequest{static_cast<int>(j), u + 1, &next.projectors[j], start});
}

void HardwareUnit::Impl::endRun(UnitStats&) {
  for (auto& s : scanouts) s->stop();
  hc.frame_edges += edges->edges() - edges_before;
}

void HardwareUnit::Impl::pollControllers(UnitStats& st) {
  const ControllerSequence sequence{plan, unit, sequence_timing};
  for (std::size_t j = 0; j < controllers.size(); ++j) {
    ControllerRig& r = controllers[j];
    if (r.driver) pollController(*r.driver, r.lost, static_cast<int>(j), sequence, st);
  }
}

void HardwareUnit::Impl::addCounters(UnitStats& s) const {
  for (const auto& r : controllers)
    if (r.driver) s.controller_reconnects += r.driver->counters().reconnects;
  for (const auto& h : scanouts) {
    const ScanoutCounters c = h->counters();
    s.presents += c.presented;
    // The projector kept its last frame: the source had none, the request came too late, or
    // the hand-off was busy. All three are display frames missed.
    s.present_repeats += c.repeated + c.superseded + c.busy;
  }
}

UnitStats HardwareUnit::stats() const {
  return impl_->loop->stats();
}

HardwareCounters HardwareUnit::counters() const {
  HardwareCounters c = impl_->hc;
  c.camera_errors = impl_->loop->cameraErrors().count;
  if (!impl_->loop->cameraErrors().last.empty()) c.last_error = impl_->loop->cameraErrors().last;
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
  return impl_->loop->nextFrame();
}
int HardwareUnit::edgeProjector() const {
  return impl_->edge_projector;
}
std::vector<std::string> HardwareUnit::devices() const {
  return impl_->device_lines;
}
std::string HardwareUnit::realtimeWarning() const {
  return impl_->loop->realtimeWarning();
}

}  // namespace procam::unit
