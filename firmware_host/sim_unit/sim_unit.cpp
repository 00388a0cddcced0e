#include "firmware_host/sim_unit/sim_unit.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <optional>

#include <linux/videodev2.h>

#include "drivers/dlpc350.hpp"
#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "drivers/v4l2_camera.hpp"
#include "firmware_host/unit/controller_recovery.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/unit_run_loop.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/sim_dlpc350.hpp"
#include "hw/sim/sim_frame_edges.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/sim/sim_triggered_camera.hpp"
#include "hw/sim/sim_v4l2_device.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

// Trigger outputs sit on lines 0..31 of the simulated chip, each wired to line + 32, the
// camera's trigger input (the cable).
constexpr unsigned kChipLines = 64;
constexpr unsigned kInputOffset = 32;
// The vendor control the simulated sensors take for external-trigger mode (V4L2 has none).
constexpr std::uint32_t kTriggerControl = V4L2_CID_CAMERA_CLASS_BASE + 0x100;

// "gpiochip0:22" -> 22; "" -> nullopt.
std::expected<std::optional<unsigned>, std::string> lineOffset(const std::string& spec,
                                                               const std::string& what) {
  if (spec.empty()) return std::nullopt;
  const auto colon = spec.rfind(':');
  const std::string num = colon == std::string::npos ? spec : spec.substr(colon + 1);
  unsigned v = 0;
  if (num.empty() || num.size() > 3 ||
      !std::all_of(num.begin(), num.end(),
                   [](unsigned char ch) { return std::isdigit(ch) != 0; }) ||
      (v = static_cast<unsigned>(std::stoul(num))) >= kInputOffset)
    return std::unexpected(what + ": value '" + spec + "': expected chip:line with line under " +
                           std::to_string(kInputOffset) + " in the simulated unit");
  return v;
}

}  // namespace

// The simulated unit's devices for the unit's run loop (unit_run_loop.hpp): the office's light
// instead of scanouts, its frame-start edges, its fault switches.
struct SimUnit::Impl final : UnitRunDevices {
  struct CameraRig {
    int world = 0;  // index in the office
    unsigned out_line = 0, in_line = 0;
    sched::Nanos exposure{0};
    drivers::PixelFormat format = drivers::PixelFormat::Grey;
    std::unique_ptr<hw::sim::SimV4l2Device> node;
    hw::sim::SimTriggeredCameraConfig sim_cfg;
    std::unique_ptr<hw::sim::SimTriggeredCamera> sim;
    std::unique_ptr<drivers::V4l2Camera> driver;
    std::unique_ptr<drivers::FrameMatcher> matcher;
    std::uint64_t sensor_drops_before = 0;  // of sensors replaced after a hang
    bool hung = false;                      // the injected fault: the sensor delivers nothing
  };
  struct ControllerRig {
    std::unique_ptr<hw::sim::SimDlpc350> sim;
    std::unique_ptr<drivers::Dlpc350> driver;
    bool lost = false;
  };

  hw::UnitDescription unit;
  SimUnitOptions opt;
  explicit Impl(const SimUnitOptions& o)
      : own_clock(o.real_time
                      ? std::unique_ptr<sched::Clock>(new sched::MonotonicClock)
                      : std::make_unique<sched::SimulatedClock>(sched::TimePoint{}, o.clock)),
        clock(*own_clock) {}

  std::unique_ptr<sched::Clock> own_clock;
  sched::Clock& clock;
  std::unique_ptr<hw::sim::OfficeWorld> world;
  std::unique_ptr<hw::sim::LightTransport> light;
  std::unique_ptr<hw::sim::SimGpioChip> chip;
  std::vector<CameraRig> cams;
  std::unique_ptr<drivers::GpioTriggerSink> sink;
  std::vector<ControllerRig> controllers;
  std::vector<int> projector_world;
  int edge_projector = 0;
  sched::SlotPlan plan;
  drivers::SequenceTiming sequence_timing;
  std::unique_ptr<CpuFrameComposer> composer;
  PeriodicLateWake late_wake{0, Nanos(0)};
  std::uint64_t late_before = 0;                  // late_wake's count when the run began
  std::unique_ptr<hw::sim::SimFrameEdges> edges;  // this run's (the executive reads them)
  std::unique_ptr<UnitRunLoop> loop;

  std::vector<cv::Mat> last_shown;
  std::vector<bool> to_show;  // present(): the projectors whose new frame the office takes
  std::vector<bool> absent;
  std::string run_failure;  // the first failure of the simulation during a run

  std::expected<void, std::string> build();
  std::expected<void, std::string> buildCamera(int c);
  // The drivers' holds on the devices, taken at build and again after lendDevices().
  std::expected<void, std::string> openTriggerSink();
  std::expected<void, std::string> openCameraDriver(int c);
  std::expected<void, std::string> reclaimDevices();
  // Gives the run loop the cameras' and triggers' drivers as they are now (after each open or
  // lend).
  void connectLoop();
  void applyWorldFaults(std::int64_t unit_frame);
  void fill(int c, std::span<std::uint8_t> image, sched::TimePoint start);
  void fail(std::string message) {
    if (run_failure.empty()) run_failure = std::move(message);
  }

  // UnitRunDevices
  std::expected<sched::EdgeSource*, std::string> beginRun(std::int64_t base,
                                                          const FrameSource& source) override;
  void present(std::int64_t unit_frame, const sched::FramePlan& next, sched::TimePoint start,
               const FrameSource& source, UnitStats& stats) override;
  void endRun(UnitStats& stats) override;
  void pollControllers(UnitStats& stats) override;
  void addCounters(UnitStats& stats) const override;
  const std::string& failure() const override { return run_failure; }
};

std::expected<std::unique_ptr<SimUnit>, std::string> SimUnit::create(
    const std::string& unit_file, const std::string& installation_file, SimUnitOptions options) {
  auto unit = hw::loadUnitFile(unit_file);
  if (!unit) return std::unexpected(unit.error());
  auto inst = hw::sim::loadInstallationFile(installation_file);
  if (!inst) return std::unexpected(inst.error());
  return create(std::move(*unit), std::move(*inst), options);
}

std::expected<std::unique_ptr<SimUnit>, std::string> SimUnit::create(
    hw::UnitDescription unit, hw::sim::Installation installation, SimUnitOptions options) {
  // The devices must be the same by name, resolution and rate. The installation may name
  // another unit with those devices: default.yaml is office1998.yaml's simulated twin, and
  // office1998.yaml (the installation) names the latter.
  hw::sim::Installation same_devices = installation;
  same_devices.unit.clear();
  if (auto ok = hw::sim::checkAgainstUnit(same_devices, unit); !ok)
    return std::unexpected(ok.error());
  auto impl = std::make_unique<Impl>(options);
  impl->unit = std::move(unit);
  // In real time the real-time thread asks for SCHED_FIFO as a unit's does (where it is not
  // permitted the executive says so and goes on).
  if (options.real_time) impl->unit.realtime.fifo = true;
  impl->opt = options;
  auto world = hw::sim::OfficeWorld::create(std::move(installation));
  if (!world) return std::unexpected(world.error());
  impl->world = std::move(*world);
  if (auto b = impl->build(); !b) return std::unexpected(b.error());
  return std::unique_ptr<SimUnit>(new SimUnit(std::move(impl)));
}

std::expected<void, std::string> SimUnit::Impl::build() {
  const std::string& file = unit.source_file;
  auto built = sched::buildPlan(unit.plan, unit.timing);
  if (!built) return std::unexpected(file + ": plan: " + built.error());
  plan = std::move(*built);
  light = std::make_unique<hw::sim::LightTransport>(*world);

  hw::sim::SimGpioConfig g;
  g.name = "sim-unit-gpio";
  g.lines = kChipLines;
  g.seed = opt.seed;
  g.history_limit = 1024;  // the unit never reads it back; long runs must not grow
  // The trigger path's latency (unit file: trigger edge to exposure start) is split between the
  // GPIO output and the sensor, so the sum stays inside [min, max] as the matcher expects.
  Nanos lat_min = Nanos::max(), lat_span{0};
  for (const auto& c : unit.timing.cameras) {
    lat_min = std::min(lat_min, c.trigger_latency_min);
    lat_span = std::max(lat_span, c.trigger_latency_max - c.trigger_latency_min);
  }
  if (unit.timing.cameras.empty()) lat_min = Nanos(0);
  g.output_latency = lat_min / 2;
  g.output_jitter = lat_span / 4;
  chip = std::make_unique<hw::sim::SimGpioChip>(clock, g);

  cams.resize(unit.cameras.size());
  for (std::size_t c = 0; c < unit.cameras.size(); ++c) {
    const auto& d = unit.cameras[c];
    CameraRig& rig = cams[c];
    rig.world = world->cameraIndex(d.name);
    auto line = lineOffset(d.trigger_line, file + ": cameras." + d.name + ".trigger_line");
    if (!line) return std::unexpected(line.error());
    rig.out_line = line->value_or(static_cast<unsigned>(c));
    rig.in_line = rig.out_line + kInputOffset;
    for (std::size_t o = 0; o < c; ++o)
      if (cams[o].out_line == rig.out_line)
        return std::unexpected(file + ": cameras." + d.name + ".trigger_line: line " +
                               std::to_string(rig.out_line) + " is also camera " +
                               unit.cameras[o].name + "'s: expected one line per camera");
    chip->connect(rig.out_line, rig.in_line);
    if (auto b = buildCamera(static_cast<int>(c)); !b) return b;
  }
  if (auto s = openTriggerSink(); !s) return s;

  // The frame lock follows the first projector whose frame-start line the unit wires, else the
  // first projector (the simulated unit always has the edges).
  for (std::size_t j = 0; j < unit.projectors.size(); ++j)
    projector_world.push_back(world->projectorIndex(unit.projectors[j].name));
  edge_projector = 0;
  for (std::size_t j = 0; j < unit.projectors.size(); ++j)
    if (!unit.projectors[j].frame_start_line.empty()) {
      edge_projector = static_cast<int>(j);
      break;
    }

  // USB controllers: the real driver on a simulated DLPC350, programmed and started now.
  sequence_timing.frame_period = sched::framePeriodForRate(unit.timing.frame_rate_hz);
  controllers.resize(unit.projectors.size());
  for (std::size_t j = 0; j < unit.projectors.size(); ++j) {
    if (unit.projectors[j].controller != "dlpc350" && !opt.dlpc350_for_all) continue;
    ControllerRig& r = controllers[j];
    hw::sim::SimDlpc350Config dc;
    dc.video_frame_period = sequence_timing.frame_period;
    r.sim = std::make_unique<hw::sim::SimDlpc350>(clock, dc);
    r.driver = std::make_unique<drivers::Dlpc350>(r.sim->port(), clock);
    drivers::SequenceTiming t = sequence_timing;
    t.plane_exposure = unit.timing.projectors[j].plane_exposure;
    if (auto p = r.driver->programPlan(plan, static_cast<int>(j), t); !p)
      return std::unexpected("projector " + unit.projectors[j].name + ": " + p.error().message);
    if (auto s = r.driver->start(); !s)
      return std::unexpected("projector " + unit.projectors[j].name + ": " + s.error().message);
  }

  std::vector<cv::Size> sizes;
  for (const auto& p : unit.projectors) sizes.emplace_back(p.width, p.height);
  auto comp = CpuFrameComposer::create(sizes, plan.code_patterns, unit.plan.references);
  if (!comp) return std::unexpected(file + ": " + comp.error());
  composer = std::make_unique<CpuFrameComposer>(std::move(*comp));
  last_shown.resize(unit.projectors.size());
  to_show.assign(unit.projectors.size(), false);
  absent.assign(unit.projectors.size(), false);
  late_wake = PeriodicLateWake(opt.faults.late_wake_every, opt.faults.late_wake);
  loop = std::make_unique<UnitRunLoop>(
      unit, clock, *this, *composer,
      UnitRunOptions{opt.captures, opt.faults.late_wake_every > 0 ? &late_wake : nullptr, opt.costs,
                     opt.seed});
  connectLoop();
  return {};
}

void SimUnit::Impl::connectLoop() {
  auto& run_cams = loop->cameras();
  run_cams.resize(cams.size());
  for (std::size_t c = 0; c < cams.size(); ++c) {
    CameraRig* rig = &cams[c];
    RunCamera& rc = run_cams[c];
    rc.name = unit.cameras[c].name;
    rc.driver = rig->driver.get();
    rc.matcher = rig->matcher.get();
    rc.exposure = rig->exposure;
    // Through the rig, not its sensor: a stall fault replaces the sensor, and a hung one is
    // silent.
    rc.service = [rig] {
      if (!rig->hung) rig->sim->service();
    };
  }
  loop->setTriggerSink(sink.get());
}

std::expected<void, std::string> SimUnit::Impl::buildCamera(int c) {
  const auto& d = unit.cameras[static_cast<std::size_t>(c)];
  const auto& t = unit.timing.cameras[static_cast<std::size_t>(c)];
  CameraRig& rig = cams[static_cast<std::size_t>(c)];
  rig.exposure = t.exposure;
  rig.format = d.pixel_format == "Y16" ? drivers::PixelFormat::Y16 : drivers::PixelFormat::Grey;
  const int bits = world->camera(rig.world).sensor.bits;
  if ((rig.format == drivers::PixelFormat::Grey) != (bits == 8))
    return std::unexpected(unit.source_file + ": cameras." + d.name + ".pixel_format: value '" +
                           d.pixel_format + "': expected " + (bits == 8 ? "GREY" : "Y16") +
                           " for the installation's " + std::to_string(bits) + "-bit sensor");
  hw::sim::SimV4l2Config vc;
  vc.name = "/dev/video-" + d.name;
  const auto w = static_cast<std::uint32_t>(d.width), h = static_cast<std::uint32_t>(d.height);
  vc.modes = {{V4L2_PIX_FMT_GREY, w, h, t.max_fps}, {V4L2_PIX_FMT_Y16, w, h, t.max_fps}};
  vc.trigger_control = kTriggerControl;
  rig.node = std::make_unique<hw::sim::SimV4l2Device>(vc);

  rig.sim_cfg.trigger_line = rig.in_line;
  const Nanos lat_min = t.trigger_latency_min;
  rig.sim_cfg.latency = lat_min - lat_min / 2;
  rig.sim_cfg.jitter = (t.trigger_latency_max - t.trigger_latency_min) / 2;
  rig.sim_cfg.seed = opt.seed * 1000 + static_cast<std::uint64_t>(c) + 1;
  const auto& f = opt.faults;
  if (f.drop_every > 0 && (f.drop_camera < 0 || f.drop_camera == c))
    rig.sim_cfg.drop_every = f.drop_every;
  rig.sim_cfg.scene = [this, c](std::span<std::uint8_t> image, sched::TimePoint start) {
    fill(c, image, start);
  };
  auto sim = hw::sim::SimTriggeredCamera::create(*chip, *rig.node, rig.sim_cfg);
  if (!sim) return std::unexpected("camera " + d.name + ": " + sim.error().message);
  rig.sim = std::move(*sim);
  if (auto o = openCameraDriver(c); !o) return o;
  rig.matcher = std::make_unique<drivers::FrameMatcher>(
      c, drivers::MatchConfig{t.trigger_latency_min, t.trigger_latency_max, Nanos(10'000),
                              t.exposure, t.readout});
  return {};
}

std::expected<void, std::string> SimUnit::Impl::openTriggerSink() {
  std::vector<unsigned> out_lines;
  std::vector<drivers::TriggerLine> lines;
  for (std::size_t c = 0; c < cams.size(); ++c) {
    out_lines.push_back(cams[c].out_line);
    lines.push_back({static_cast<int>(c), Nanos(20'000)});
  }
  auto outs = chip->requestOutputs(drivers::OutputRequest{out_lines, "procam-triggers", false, 0});
  if (!outs) return std::unexpected("trigger lines: " + outs.error().message);
  sink = std::make_unique<drivers::GpioTriggerSink>(clock, std::move(*outs), lines);
  return {};
}

std::expected<void, std::string> SimUnit::Impl::openCameraDriver(int c) {
  const auto& d = unit.cameras[static_cast<std::size_t>(c)];
  const auto& t = unit.timing.cameras[static_cast<std::size_t>(c)];
  CameraRig& rig = cams[static_cast<std::size_t>(c)];
  rig.driver = std::make_unique<drivers::V4l2Camera>(rig.node->open(),
                                                     drivers::V4l2Options{kTriggerControl, 1, 0});
  drivers::CameraConfig cc;
  cc.width = static_cast<std::uint32_t>(d.width);
  cc.height = static_cast<std::uint32_t>(d.height);
  cc.format = rig.format;
  cc.exposure = t.exposure;
  cc.gain = d.gain;
  cc.external_trigger = true;
  cc.buffers = 8;
  if (auto r = rig.driver->configure(cc); !r)
    return std::unexpected("camera " + d.name + ": " + r.error().message);
  if (auto r = rig.driver->start(); !r)
    return std::unexpected("camera " + d.name + ": " + r.error().message);
  return {};
}

// After lendDevices(): the drivers take their devices back (refused while another holder has a
// trigger line or a node's buffers). A failed camera is left closed, to be tried again.
std::expected<void, std::string> SimUnit::Impl::reclaimDevices() {
  if (!sink)
    if (auto s = openTriggerSink(); !s)
      return std::unexpected(s.error() + " (lent by lendDevices(): expected its holder gone)");
  for (std::size_t c = 0; c < cams.size(); ++c) {
    if (cams[c].driver) continue;
    if (auto o = openCameraDriver(static_cast<int>(c)); !o) {
      cams[c].driver.reset();
      return std::unexpected(o.error() + " (lent by lendDevices(): expected its holder gone)");
    }
  }
  connectLoop();
  return {};
}

// The sensor's exposure: the office's light during [start, start + exposure), read out into
// the V4L2 buffer (rows are packed: the node's stride is the width).
void SimUnit::Impl::fill(int c, std::span<std::uint8_t> image, sched::TimePoint start) {
  if (!opt.captures) return;
  // The office's light reaching the sensor: physics, not the unit's code (the capture task's
  // dequeue that asks for it is charged).
  sched::UnchargedScope physics;
  const CameraRig& rig = cams[static_cast<std::size_t>(c)];
  auto img = light->capture(hw::sim::Exposure{rig.world, start, rig.exposure});
  if (!img) {
    fail("camera " + unit.cameras[static_cast<std::size_t>(c)].name + ": " + img.error());
    return;
  }
  const std::size_t bytes = img->total() * img->elemSize();
  if (!img->isContinuous() || bytes != image.size()) {
    fail("camera " + unit.cameras[static_cast<std::size_t>(c)].name + ": image of " +
         std::to_string(bytes) + " bytes for a buffer of " + std::to_string(image.size()));
    return;
  }
  std::memcpy(image.data(), img->data, bytes);
}

SimUnit::SimUnit(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimUnit::~SimUnit() = default;

std::expected<void, std::string> SimUnit::run(std::int64_t frames, const RunHooks& hooks) {
  // The unit's cycle, rotated so that the executive's frame 0 is the unit's next frame.
  sched::SlotPlan p = impl_->plan;
  const auto n = static_cast<std::int64_t>(p.frames.size());
  std::rotate(p.frames.begin(), p.frames.begin() + impl_->loop->nextFrame() % n, p.frames.end());
  return impl_->loop->execute(p, frames, hooks);
}

std::expected<void, std::string> SimUnit::runPlan(const sched::SlotPlan& plan, std::int64_t frames,
                                                  const RunHooks& hooks) {
  if (auto shape = checkPlanShape(plan, impl_->plan); !shape) return shape;
  return impl_->loop->execute(plan, frames, hooks);
}

std::expected<sched::EdgeSource*, std::string> SimUnit::Impl::beginRun(std::int64_t base,
                                                                       const FrameSource&) {
  run_failure.clear();
  if (auto r = reclaimDevices(); !r) return std::unexpected(r.error());
  const auto& inst = world->installation();
  edges = std::make_unique<hw::sim::SimFrameEdges>(
      world->clock(), Nanos(static_cast<std::int64_t>(inst.clock.jitter_us * 1000.0)),
      opt.seed + static_cast<std::uint64_t>(base) * 7919u, clock.now());
  late_before = late_wake.injected();
  return edges.get();
}

void SimUnit::Impl::endRun(UnitStats& stats) {
  stats.injected_late_wakes += late_wake.injected() - late_before;
}

void SimUnit::Impl::applyWorldFaults(std::int64_t u) {
  const SimUnitFaults& f = opt.faults;
  if (f.usb_unplug.on()) {
    const auto j = static_cast<std::size_t>(f.usb_unplug.device);
    if (j < controllers.size() && controllers[j].sim) {
      if (u == f.usb_unplug.from) controllers[j].sim->unplug();
      if (u == f.usb_unplug.to) controllers[j].sim->replug(/*power_cycle=*/true);
    }
  }
  if (f.camera_stall.on()) {
    const auto c = static_cast<std::size_t>(f.camera_stall.device);
    if (c < cams.size()) {
      CameraRig& cam = cams[c];
      const bool hang = f.camera_stall.covers(u);
      if (cam.hung && !hang) {
        // The sensor comes back as after a power cycle: the triggers it missed are gone.
        cam.sensor_drops_before += cam.sim->dropped();
        cam.sim.reset();
        auto sim = hw::sim::SimTriggeredCamera::create(*chip, *cam.node, cam.sim_cfg);
        if (!sim)
          fail("camera " + unit.cameras[c].name + ": " + sim.error().message);
        else
          cam.sim = std::move(*sim);
      }
      cam.hung = hang;
    }
  }
  if (f.projector_gone.on() && f.projector_gone.device == edge_projector)
    edges->setEnabled(!f.projector_gone.covers(u), clock.now());
}

void SimUnit::Impl::present(std::int64_t u, const sched::FramePlan& next, sched::TimePoint start,
                            const FrameSource& source, UnitStats& st) {
  applyWorldFaults(u);  // a few checks a frame (charged, as the unit's own bookkeeping would be)
  const auto& pclock = world->clock();
  // The projector frame that starts nearest to the unit's next frame.
  const std::int64_t pframe = pclock.frameAt(start + pclock.nominalPeriod() / 4);
  for (std::size_t j = 0; j < unit.projectors.size(); ++j) {
    const int wj = projector_world[j];
    const bool gone = opt.faults.projector_gone.device == static_cast<int>(j) &&
                      opt.faults.projector_gone.covers(u + 1);
    if (gone) {
      ++st.present_refused;
      if (!absent[j]) {
        absent[j] = true;
        ++st.projector_losses;
        // Off the link, the projector is dark in the office.
        if (opt.captures) {
          last_shown[j] = cv::Mat::zeros(world->projector(wj).model.size, CV_32SC1);
          to_show[j] = true;
        }
      }
      continue;
    }
    if (absent[j]) {
      absent[j] = false;
      ++st.projector_returns;
    }
    FrameRequest req{static_cast<int>(j), u + 1, &next.projectors[j], start};
    cv::Mat m = source(req);
    if (m.empty()) {
      ++st.present_repeats;
      continue;
    }
    ++st.presents;
    // The same buffer again is the same picture: the projector repeats what it has.
    if (opt.captures && m.data != last_shown[j].data) to_show[j] = true;
    last_shown[j] = m;
  }
  // The projectors' light in the office: physics, not the unit's work, in one uncharged scope
  // after the frames are handed over (a scope reads the thread's CPU clock twice, a system call
  // of about a microsecond here, part of which the clock cannot help charging).
  sched::UnchargedScope physics;
  for (std::size_t j = 0; j < to_show.size(); ++j) {
    if (!to_show[j]) continue;
    to_show[j] = false;
    if (auto r = light->show(projector_world[j], pframe, last_shown[j]); !r) fail(r.error());
  }
}

void SimUnit::Impl::pollControllers(UnitStats& st) {
  const ControllerSequence sequence{plan, unit, sequence_timing};
  for (std::size_t j = 0; j < controllers.size(); ++j) {
    ControllerRig& r = controllers[j];
    if (!r.driver) continue;
    // The controller's command log is for tests of it; the unit never reads it. Cleared before
    // each poll, it holds at most one poll's commands (and a reprogramming's).
    r.sim->clearLog();
    pollController(*r.driver, r.lost, static_cast<int>(j), sequence, st);
  }
}

void SimUnit::Impl::addCounters(UnitStats& s) const {
  for (const auto& c : cams) s.sensor_drops += c.sensor_drops_before + c.sim->dropped();
  for (const auto& r : controllers)
    if (r.driver) s.controller_reconnects += r.driver->counters().reconnects;
}

UnitStats SimUnit::stats() const {
  return impl_->loop->stats();
}

const hw::UnitDescription& SimUnit::unit() const {
  return impl_->unit;
}
const SimUnitOptions& SimUnit::options() const {
  return impl_->opt;
}
const sched::SlotPlan& SimUnit::plan() const {
  return impl_->plan;
}
sched::Clock& SimUnit::clock() {
  return impl_->clock;
}
hw::sim::OfficeWorld& SimUnit::world() {
  return *impl_->world;
}
hw::sim::LightTransport& SimUnit::light() {
  return *impl_->light;
}
std::int64_t SimUnit::nextFrame() const {
  return impl_->loop->nextFrame();
}
int SimUnit::edgeProjector() const {
  return impl_->edge_projector;
}
unsigned SimUnit::triggerLine(int camera) const {
  return impl_->cams[static_cast<std::size_t>(camera)].out_line;
}
unsigned SimUnit::cameraInputLine(int camera) const {
  return impl_->cams[static_cast<std::size_t>(camera)].in_line;
}
bool SimUnit::hasController(int projector) const {
  return impl_->controllers[static_cast<std::size_t>(projector)].driver != nullptr;
}
CpuFrameComposer& SimUnit::composer() {
  return *impl_->composer;
}
void SimUnit::requestStop() {
  impl_->loop->requestStop();
}
std::optional<sched::ExecutiveStats> SimUnit::runStats() const {
  return impl_->loop->runStats();
}

SimUnitDevices SimUnit::lendDevices() {
  Impl& m = *impl_;
  m.sink.reset();                           // the trigger lines' request
  for (auto& c : m.cams) c.driver.reset();  // STREAMOFF, unmapped, REQBUFS 0
  m.connectLoop();
  SimUnitDevices d;
  d.chip = m.chip.get();
  d.trigger_control = kTriggerControl;
  for (auto& c : m.cams) {
    Impl::CameraRig* rig = &c;
    // Through the rig, not its sensor: a stall fault replaces the sensor, and a hung one is
    // silent.
    d.cameras.push_back({c.node.get(), [rig] {
                           if (!rig->hung) rig->sim->service();
                         }});
  }
  for (auto& r : m.controllers) d.controllers.push_back(r.sim.get());
  return d;
}

}  // namespace procam::unit
