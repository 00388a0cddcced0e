// Opening a hardware unit: every device the unit description names, through the openers of
// HardwareDevices and the real drivers; each missing or refusing device becomes one line naming
// the unit file, the device's entry and key, the value, what the driver said and what was
// expected.
#include <optional>
#include <string>

#include "drivers/v4l2_camera.hpp"
#include "firmware_host/unit/hardware_unit_impl.hpp"
#include "sched/plan_builder.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

std::optional<drivers::PixelFormat> formatOf(const std::string& name) {
  if (name == "GREY") return drivers::PixelFormat::Grey;
  if (name == "Y16") return drivers::PixelFormat::Y16;
  if (name == "YUYV") return drivers::PixelFormat::Yuyv;
  return std::nullopt;
}

}  // namespace

drivers::GpioChip* HardwareUnit::Impl::chip(const std::string& entry, const std::string& key,
                                            const LineSpec& line, const std::string& value,
                                            const HardwareDevices& dev) {
  auto it = chips.find(line.chip);
  if (it != chips.end()) return it->second.get();
  auto c = dev.gpio_chip(line.chip);
  if (!c) {
    problem(entry, key, value, c.error().message,
            "GPIO chip " + line.chip + " (/dev/" + line.chip + ", libgpiod) with line " +
                std::to_string(line.offset));
    chips[line.chip] = nullptr;  // reported once
    return nullptr;
  }
  device_lines.push_back("GPIO chip " + line.chip + ": " + (*c)->describe());
  return (chips[line.chip] = std::move(*c)).get();
}

void HardwareUnit::Impl::openCameras(const HardwareDevices& dev) {
  std::string trigger_chip;
  std::vector<unsigned> out_lines;
  std::vector<drivers::TriggerLine> lines;
  cams.resize(unit.cameras.size());
  for (std::size_t c = 0; c < unit.cameras.size(); ++c) {
    const auto& d = unit.cameras[c];
    const auto& t = unit.timing.cameras[c];
    const std::string entry = "cameras[" + std::to_string(c) + "] '" + d.name + "'";
    CameraRig& rig = cams[c];
    rig.exposure = t.exposure;
    // The host triggers every capture in its slot: a camera without a trigger line cannot be
    // synchronised with the plan.
    if (d.trigger_line.empty()) {
      problem(entry, "trigger_line", "", "not wired",
              "a GPIO output CHIP:OFFSET: hardware mode triggers each capture from the host");
    } else if (auto line = parseLineSpec(d.trigger_line); !line) {
      problem(entry, "trigger_line", d.trigger_line, "malformed", line.error());
    } else if (!trigger_chip.empty() && line->chip != trigger_chip) {
      problem(entry, "trigger_line", d.trigger_line, "on another chip than the first camera's",
              "every trigger line on " + trigger_chip + " (one bulk request)");
    } else if (chip(entry, "trigger_line", *line, d.trigger_line, dev) != nullptr) {
      trigger_chip = line->chip;
      out_lines.push_back(line->offset);
      lines.push_back({static_cast<int>(c), Nanos(0)});
    }

    std::unique_ptr<drivers::Camera> camera;
    if (d.backend == "v4l2") {
      auto node = dev.v4l2_node(d.device);
      if (!node) {
        problem(entry, "device", d.device, node.error().message,
                "the camera's V4L2 capture node (is it plugged in? /dev/video* and the video "
                "group)");
        continue;
      }
      camera = std::make_unique<drivers::V4l2Camera>(
          std::move(*node), drivers::V4l2Options{opt.v4l2_trigger_control, 1, 0});
    } else if (d.backend == "libcamera") {
      auto cam = dev.libcamera(d.device);
      if (!cam) {
        problem(entry, "device", d.device, cam.error().message,
                "a camera libcamera lists (cam --list)");
        continue;
      }
      camera = std::move(*cam);
    } else {
      problem(entry, "backend", d.backend, "a simulated camera",
              "v4l2 or libcamera in hardware mode (a 'sim' camera runs only with --simulate)");
      continue;
    }
    drivers::CameraConfig cc;
    cc.width = static_cast<std::uint32_t>(d.width);
    cc.height = static_cast<std::uint32_t>(d.height);
    cc.format = formatOf(d.pixel_format).value_or(drivers::PixelFormat::Grey);
    cc.exposure = t.exposure;
    cc.gain = d.gain;
    cc.external_trigger = true;
    cc.buffers = 8;
    if (auto r = camera->configure(cc); !r) {
      problem(entry, "device", d.device, r.error().message,
              "a camera that takes " + std::to_string(d.width) + "x" + std::to_string(d.height) +
                  " " + d.pixel_format + " with an external trigger");
      continue;
    }
    if (auto r = camera->start(); !r) {
      problem(entry, "device", d.device, r.error().message, "a camera that starts streaming");
      continue;
    }
    device_lines.push_back("camera " + d.name + ": " + camera->describe());
    rig.driver = std::move(camera);
    rig.matcher = std::make_unique<drivers::FrameMatcher>(
        static_cast<int>(c), drivers::MatchConfig{t.trigger_latency_min, t.trigger_latency_max,
                                                  opt.match_tolerance, t.exposure, t.readout});
  }
  if (!out_lines.empty() && out_lines.size() == unit.cameras.size()) {
    auto outs = chips[trigger_chip]->requestOutputs(
        drivers::OutputRequest{out_lines, "procam-triggers", false, 0});
    if (!outs) {
      problem("cameras", "trigger_line", trigger_chip, outs.error().message,
              "free output lines (no other process holding them)");
      return;
    }
    sink = std::make_unique<drivers::GpioTriggerSink>(*clock, std::move(*outs), lines);
  }
}

void HardwareUnit::Impl::openProjectors(const HardwareDevices& dev) {
  sequence_timing.frame_period = sched::framePeriodForRate(unit.timing.frame_rate_hz);
  controllers.resize(unit.projectors.size());
  for (std::size_t j = 0; j < unit.projectors.size(); ++j) {
    const auto& p = unit.projectors[j];
    const std::string entry = "projectors[" + std::to_string(j) + "] '" + p.name + "'";
    // The frame lock follows the first projector whose frame-start line is wired.
    if (!p.frame_start_line.empty() && edge_projector < 0) {
      if (auto line = parseLineSpec(p.frame_start_line); !line) {
        problem(entry, "frame_start_line", p.frame_start_line, "malformed", line.error());
      } else if (auto* c = chip(entry, "frame_start_line", *line, p.frame_start_line, dev)) {
        auto in = c->requestEdges(drivers::EdgeRequest{line->offset, "procam-frame-start",
                                                       drivers::EdgeKind::Rising, false});
        if (!in) {
          problem(entry, "frame_start_line", p.frame_start_line, in.error().message,
                  "a free input line with edge events");
        } else {
          edges = std::make_unique<drivers::GpioEdgeSource>(std::move(*in));
          edge_projector = static_cast<int>(j);
        }
      }
    }
    // The controller: programmed with the plan and started now, so that a controller that is
    // absent or refuses the sequence stops the daemon before anything runs.
    if (p.controller == "dlpc350") {
      if (p.usb.empty()) {
        problem(entry, "usb", "", "not given", "the DLPC350's USB id (0451:6401)");
      } else if (auto id = parseUsbId(p.usb); !id) {
        problem(entry, "usb", p.usb, "malformed", id.error());
      } else {
        id->label = "DLPC350 " + p.name;
        auto t = dev.usb(*id);
        if (!t) {
          problem(entry, "usb", p.usb, t.error().message,
                  "the projector's DLPC350 on USB (powered, cabled, udev rule for the procam "
                  "group)");
        } else {
          auto d = std::make_unique<drivers::Dlpc350>(std::move(*t), *clock);
          drivers::SequenceTiming timing = sequence_timing;
          timing.plane_exposure = unit.timing.projectors[j].plane_exposure;
          auto r = d->programPlan(plan, static_cast<int>(j), timing);
          if (r) r = d->start();
          if (!r)
            problem(entry, "usb", p.usb, r.error().message,
                    "a DLPC350 that takes the plan's 24-plane sequence");
          else {
            device_lines.push_back("controller " + p.name + ": " + d->describe());
            controllers[j].driver = std::move(d);
          }
        }
      }
    } else if (p.controller == "dlpc900") {
      problem(entry, "controller", p.controller, "no DLPC900 driver yet",
              "dlpc350 or generic (a projector whose sequence is set up by hand)");
    }
    if (p.scanout_connector.empty()) {
      problem(entry, "scanout_connector", "", "not given",
              "the KMS connector of the projector's video input (HDMI-A-1)");
      continue;
    }
    auto s = dev.scanout(p.scanout_connector);
    if (!s) {
      problem(entry, "scanout_connector", p.scanout_connector, s.error().message,
              "a connected KMS output (/dev/dri/card*) to the projector");
      continue;
    }
    if ((*s)->width() != static_cast<std::uint32_t>(p.width) ||
        (*s)->height() != static_cast<std::uint32_t>(p.height)) {
      problem(entry, "scanout_connector", p.scanout_connector,
              "mode " + std::to_string((*s)->width()) + "x" + std::to_string((*s)->height()),
              "the projector's " + std::to_string(p.width) + "x" + std::to_string(p.height));
      continue;
    }
    device_lines.push_back("scanout " + p.name + ": " + (*s)->describe());
    scanouts.push_back(std::make_unique<ScanoutHandoff>(*clock, std::move(*s), static_cast<int>(j),
                                                        opt.scanout_timeout));
  }
  if (edge_projector < 0 && problems.empty())
    problems.push_back(unit.source_file +
                       ": projectors: no frame_start_line: expected the GPIO input of at least "
                       "one projector's frame-start edge (hardware mode locks its frames to it)");
}

std::expected<std::unique_ptr<HardwareUnit>, std::string> HardwareUnit::open(
    hw::UnitDescription unit, sched::Clock& clock, const HardwareDevices& devices,
    HardwareUnitOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->unit = std::move(unit);
  impl->clock = &clock;
  impl->opt = options;
  auto names = unitTaskNames(impl->unit);
  if (!names) return std::unexpected(names.error());
  impl->tasks = *names;
  auto built = sched::buildPlan(impl->unit.plan, impl->unit.timing);
  if (!built) return std::unexpected(impl->unit.source_file + ": plan: " + built.error());
  impl->plan = std::move(*built);
  std::vector<cv::Size> sizes;
  for (const auto& p : impl->unit.projectors) sizes.emplace_back(p.width, p.height);
  auto comp = CpuFrameComposer::create(sizes, impl->plan.code_patterns, impl->unit.plan.references);
  if (!comp) return std::unexpected(impl->unit.source_file + ": " + comp.error());
  impl->composer = std::make_unique<CpuFrameComposer>(std::move(*comp));

  impl->openProjectors(devices);
  impl->openCameras(devices);
  if (!impl->problems.empty()) {
    std::string text = "hardware mode: " + std::to_string(impl->problems.size()) +
                       " device problem(s) in unit '" + impl->unit.name + "':";
    for (const auto& p : impl->problems) text += "\n  " + p;
    return std::unexpected(text);
  }
  impl->connectLoop();
  return std::unique_ptr<HardwareUnit>(new HardwareUnit(std::move(impl)));
}

}  // namespace procam::unit
