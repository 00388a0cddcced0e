// Hardware mode's device openers on the simulated unit's own devices (sim_unit_devices.hpp).
// Each opener hands out a handle the hardware unit owns over a device the SimUnit keeps, as a
// kernel hands out file descriptors to devices it keeps; the handles add only what a real device
// does by itself and hw/sim's devices leave to their owner: the projector sending frame-start
// pulses, the sensor reading out after a trigger, the projector taking its video frame.
#include "firmware_host/sim_unit/sim_unit_devices.hpp"

#include <linux/videodev2.h>

#include <array>
#include <cstdio>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "drivers/scanout.hpp"
#include "hw/sim/sim_dlpc350.hpp"
#include "hw/sim/sim_frame_edges.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/sim/sim_v4l2_device.hpp"
#include "render/plane_order.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

// TRIG_OUT_2 marks each 24-plane frame; its width matters to nobody who reads rising edges.
constexpr Nanos kFrameStartPulse{100'000};

// What the openers share: the lent devices and which of them are open now.
struct OfficeDevices {
  SimUnit* sim = nullptr;
  SimUnitDevices dev;
  std::string chip_name;                 // the unit file's one chip ("gpiochip0")
  std::set<unsigned> frame_start_lines;  // inputs the projector's frame-start edges arrive on
  std::vector<bool> controller_open;     // per projector
  std::vector<bool> scanout_open;        // per projector
};

// The projector's frame-start output wired to a GPIO input: the office's frame clock (its rate
// error and phase) with the installation's timestamp jitter. The projector pulses on its own;
// here the pulses up to now are put on the line whenever the driver looks, which the driver
// cannot tell apart (each edge carries its own time).
class FrameStartInput final : public drivers::GpioEdgeInput {
 public:
  FrameStartInput(std::unique_ptr<drivers::GpioEdgeInput> in, SimUnit& sim,
                  hw::sim::SimGpioChip& chip, unsigned line)
      : in_(std::move(in)),
        chip_(chip),
        line_(line),
        clock_(sim.clock()),
        edges_(
            sim.world().clock(),
            Nanos(static_cast<std::int64_t>(sim.world().installation().clock.jitter_us * 1000.0)),
            sim.options().seed * 7919u + line, sim.clock().now()) {}

  std::expected<bool, std::errc> poll(drivers::GpioEdge* edge) noexcept override {
    sched::TimePoint t;
    while (edges_.nextEdge(clock_.now(), &t)) {
      chip_.drive(line_, true, t);
      chip_.drive(line_, false, t + kFrameStartPulse);
    }
    return in_->poll(edge);
  }
  std::string describe() const override {
    return in_->describe() + " (the office's frame-start edges)";
  }

 private:
  std::unique_ptr<drivers::GpioEdgeInput> in_;
  hw::sim::SimGpioChip& chip_;
  unsigned line_;
  const sched::Clock& clock_;
  hw::sim::SimFrameEdges edges_;
};

class OfficeChip final : public drivers::GpioChip {
 public:
  explicit OfficeChip(std::shared_ptr<OfficeDevices> o) : o_(std::move(o)) {}
  drivers::Result<std::unique_ptr<drivers::GpioOutputs>> requestOutputs(
      const drivers::OutputRequest& r) override {
    return o_->dev.chip->requestOutputs(r);
  }
  drivers::Result<std::unique_ptr<drivers::GpioEdgeInput>> requestEdges(
      const drivers::EdgeRequest& r) override {
    auto in = o_->dev.chip->requestEdges(r);
    if (!in || o_->frame_start_lines.count(r.line) == 0) return in;
    return std::unique_ptr<drivers::GpioEdgeInput>(
        new FrameStartInput(std::move(*in), *o_->sim, *o_->dev.chip, r.line));
  }
  unsigned lineCount() const override { return o_->dev.chip->lineCount(); }
  std::string describe() const override {
    return o_->chip_name + " = the simulated unit's " + o_->dev.chip->describe();
  }

 private:
  std::shared_ptr<OfficeDevices> o_;
};

// A V4L2 file whose sensor reads out the exposures the trigger edges so far started whenever the
// driver looks for a frame (poll or DQBUF).
class SensorNode final : public drivers::V4l2Device {
 public:
  SensorNode(std::unique_ptr<drivers::V4l2Device> file, std::function<void()> service,
             std::string path)
      : file_(std::move(file)), service_(std::move(service)), path_(std::move(path)) {}
  int ioctl(unsigned long request, void* arg) override {
    if (request == VIDIOC_DQBUF) service_();
    return file_->ioctl(request, arg);
  }
  void* mmap(std::size_t length, off_t offset) override { return file_->mmap(length, offset); }
  void munmap(void* address, std::size_t length) override { file_->munmap(address, length); }
  int poll(Nanos timeout) override {
    service_();
    return file_->poll(timeout);
  }
  std::string describe() const override {
    return path_ + " (the simulated unit's " + file_->describe() + ")";
  }

 private:
  std::unique_ptr<drivers::V4l2Device> file_;
  std::function<void()> service_;
  std::string path_;
};

// The USB pipe to one projector's simulated DLPC350, marked free again when the driver lets go.
class ControllerPort final : public drivers::UsbTransport {
 public:
  ControllerPort(std::shared_ptr<OfficeDevices> o, std::size_t projector)
      : o_(std::move(o)), j_(projector), port_(o_->dev.controllers[projector]->port()) {
    o_->controller_open[j_] = true;
  }
  ~ControllerPort() override { o_->controller_open[j_] = false; }
  drivers::Result<void> open() override { return port_->open(); }
  void close() override { port_->close(); }
  bool isOpen() const override { return port_->isOpen(); }
  drivers::Result<void> write(const drivers::UsbReport& r, Nanos timeout) override {
    return port_->write(r, timeout);
  }
  drivers::Result<void> read(drivers::UsbReport& r, Nanos timeout) override {
    return port_->read(r, timeout);
  }
  std::string describe() const override {
    return port_->describe() + " of projector " + o_->sim->unit().projectors[j_].name;
  }

 private:
  std::shared_ptr<OfficeDevices> o_;
  std::size_t j_;
  std::unique_ptr<drivers::UsbTransport> port_;
};

// Slot words from video bytes: per channel, the slot bits each byte value carries, in the order
// the renderer packs and the controller reads them (render/plane_order.hpp).
struct VideoToWords {
  std::array<std::array<std::uint32_t, 256>, 3> bits{};  // [channel][byte]
  VideoToWords() {
    for (int k = 0; k < render::kVideoPlanes; ++k) {
      const render::PlaneLocation p = render::planeLocation(k);
      for (int v = 0; v < 256; ++v)
        if ((v >> p.bit) & 1)
          bits[static_cast<std::size_t>(p.channel)][static_cast<std::size_t>(v)] |= 1u << k;
    }
  }
};

// A projector's video input. The frame arrives as the unit's scanout puts it on the link (the
// packed planes spread over R, G and B as drivers::packedRowToXrgb does for KMS); the projector
// reads its slot words back in the controller's plane order and, like a DLP fed over its video
// port, shows them from its next frame start on. present() returns at that vblank.
class OfficeScanout final : public drivers::Scanout {
 public:
  OfficeScanout(std::shared_ptr<OfficeDevices> o, std::size_t projector, std::string connector)
      : o_(std::move(o)),
        j_(projector),
        world_(o_->sim->world().projectorIndex(o_->sim->unit().projectors[projector].name)),
        connector_(std::move(connector)),
        w_(static_cast<std::uint32_t>(o_->sim->unit().projectors[projector].width)),
        h_(static_cast<std::uint32_t>(o_->sim->unit().projectors[projector].height)),
        xrgb_(w_),
        words_(static_cast<int>(h_), static_cast<int>(w_), CV_32SC1) {
    o_->scanout_open[j_] = true;
  }
  ~OfficeScanout() override { o_->scanout_open[j_] = false; }

  drivers::Result<drivers::Presented> present(const drivers::PackedFrameView& f,
                                              Nanos timeout) override {
    if (f.width != w_ || f.height != h_ || f.stride < 3 * w_ ||
        f.pixels.size() < std::size_t{f.stride} * (h_ - 1) + 3 * w_)
      return drivers::fail(drivers::ErrorCode::InvalidArgument,
                           describe() + ": packed frame " + std::to_string(f.width) + "x" +
                               std::to_string(f.height) + ", stride " + std::to_string(f.stride) +
                               ", " + std::to_string(f.pixels.size()) + " bytes: expected " +
                               std::to_string(w_) + "x" + std::to_string(h_) +
                               " with 3 bytes a pixel");
    static const VideoToWords kDecode;
    for (std::uint32_t y = 0; y < h_; ++y) {
      drivers::packedRowToXrgb(f.pixels.subspan(std::size_t{y} * f.stride, 3 * w_), xrgb_,
                               drivers::PlaneOrder{});
      auto* row = words_.ptr<std::int32_t>(static_cast<int>(y));
      for (std::uint32_t x = 0; x < w_; ++x) {
        const std::uint32_t px = xrgb_[x];
        row[x] = static_cast<std::int32_t>(kDecode.bits[0][(px >> 16) & 0xffu] |
                                           kDecode.bits[1][(px >> 8) & 0xffu] |
                                           kDecode.bits[2][px & 0xffu]);
      }
    }
    // The frame the next vblank starts, on the projectors' own clock.
    SimUnit& sim = *o_->sim;
    sched::Clock& clock = sim.clock();
    const hw::sim::ProjectorClock& pc = sim.world().clock();
    const sched::TimePoint now = clock.now();
    const std::int64_t frame = pc.frameAt(now) + 1;
    const sched::TimePoint vblank = pc.frameStart(frame);
    if (vblank - now > timeout)
      return drivers::fail(drivers::ErrorCode::Timeout,
                           describe() + ": next vblank " + std::to_string((vblank - now).count()) +
                               " ns away: expected within the timeout of " +
                               std::to_string(timeout.count()) + " ns");
    if (sim.options().captures)
      if (auto r = sim.light().show(world_, frame, words_); !r)
        return drivers::fail(drivers::ErrorCode::Io, describe() + ": " + r.error());
    clock.sleepUntil(vblank);
    return drivers::Presented{presented_++, static_cast<std::uint32_t>(frame), vblank};
  }
  std::uint32_t width() const override { return w_; }
  std::uint32_t height() const override { return h_; }
  double refreshHz() const override { return o_->sim->unit().timing.frame_rate_hz; }
  std::string describe() const override {
    return connector_ + ": the simulated office's projector " + o_->sim->unit().projectors[j_].name;
  }

 private:
  std::shared_ptr<OfficeDevices> o_;
  std::size_t j_;
  int world_;
  std::string connector_;
  std::uint32_t w_, h_;
  std::vector<std::uint32_t> xrgb_;
  cv::Mat words_;
  std::uint64_t presented_ = 0;
};

bool sameId(const drivers::UsbDeviceId& a, const drivers::UsbDeviceId& b) {
  return a.vendor == b.vendor && a.product == b.product &&
         (a.serial.empty() || b.serial.empty() || a.serial == b.serial);
}

// The unit file's GPIO lines against the simulated unit's one chip: every line on one chip
// name, and a frame-start input on a line the cameras' wiring leaves free.
std::expected<void, std::string> checkLines(OfficeDevices& o) {
  const hw::UnitDescription& u = o.sim->unit();
  auto chipOf = [&](const std::string& entry, const std::string& key,
                    const std::string& spec) -> std::expected<LineSpec, std::string> {
    auto line = parseLineSpec(spec);
    if (!line)
      return std::unexpected(u.source_file + ": " + entry + " " + key + ": " + line.error());
    if (o.chip_name.empty()) o.chip_name = line->chip;
    if (line->chip != o.chip_name)
      return std::unexpected(u.source_file + ": " + entry + " " + key + " '" + spec +
                             "': expected chip " + o.chip_name +
                             " (the simulated unit has one GPIO chip)");
    return line;
  };
  std::map<unsigned, std::string> taken;  // line -> whose
  for (std::size_t c = 0; c < u.cameras.size(); ++c) {
    const std::string entry = "cameras[" + std::to_string(c) + "] '" + u.cameras[c].name + "'";
    if (!u.cameras[c].trigger_line.empty())
      if (auto l = chipOf(entry, "trigger_line", u.cameras[c].trigger_line); !l)
        return std::unexpected(l.error());
    taken[o.sim->triggerLine(static_cast<int>(c))] = u.cameras[c].name + "'s trigger output";
    taken[o.sim->cameraInputLine(static_cast<int>(c))] = u.cameras[c].name + "'s trigger input";
  }
  for (std::size_t j = 0; j < u.projectors.size(); ++j) {
    const auto& p = u.projectors[j];
    if (p.frame_start_line.empty()) continue;
    const std::string entry = "projectors[" + std::to_string(j) + "] '" + p.name + "'";
    auto l = chipOf(entry, "frame_start_line", p.frame_start_line);
    if (!l) return std::unexpected(l.error());
    if (l->offset >= o.dev.chip->lineCount())
      return std::unexpected(u.source_file + ": " + entry + " frame_start_line '" +
                             p.frame_start_line + "': expected a line under " +
                             std::to_string(o.dev.chip->lineCount()) + " on the simulated chip");
    if (auto t = taken.find(l->offset); t != taken.end())
      return std::unexpected(u.source_file + ": " + entry + " frame_start_line '" +
                             p.frame_start_line + "': line " + std::to_string(l->offset) +
                             " is camera " + t->second +
                             " in the simulated unit: expected a free line");
    o.frame_start_lines.insert(l->offset);
  }
  return {};
}

}  // namespace

std::uint32_t simUnitTriggerControl() {
  return V4L2_CID_CAMERA_CLASS_BASE + 0x100;
}

std::expected<HardwareDevices, std::string> simUnitHardwareDevices(SimUnit& sim) {
  auto o = std::make_shared<OfficeDevices>();
  o->sim = &sim;
  o->dev = sim.lendDevices();
  const hw::UnitDescription& u = sim.unit();
  o->controller_open.assign(u.projectors.size(), false);
  o->scanout_open.assign(u.projectors.size(), false);
  if (auto c = checkLines(*o); !c) return std::unexpected(c.error());

  HardwareDevices d;
  d.gpio_chip =
      [o](const std::string& name) -> drivers::Result<std::unique_ptr<drivers::GpioChip>> {
    if (name != o->chip_name)
      return drivers::fail(
          drivers::ErrorCode::NotFound,
          "no GPIO chip " + name + " in the simulated unit (it has " +
              (o->chip_name.empty() ? std::string("one, unnamed by the unit file") : o->chip_name) +
              ")");
    return std::unique_ptr<drivers::GpioChip>(new OfficeChip(o));
  };
  d.v4l2_node =
      [o](const std::string& path) -> drivers::Result<std::unique_ptr<drivers::V4l2Device>> {
    const auto& cams = o->sim->unit().cameras;
    for (std::size_t c = 0; c < cams.size(); ++c)
      if (cams[c].backend == "v4l2" && cams[c].device == path)
        return std::unique_ptr<drivers::V4l2Device>(
            new SensorNode(o->dev.cameras[c].node->open(), o->dev.cameras[c].service, path));
    return drivers::fail(drivers::ErrorCode::NotFound,
                         "no V4L2 node " + path + " in the simulated unit (its cameras' device)");
  };
  d.libcamera = [](const std::string& id) -> drivers::Result<std::unique_ptr<drivers::Camera>> {
    return drivers::fail(drivers::ErrorCode::NotFound,
                         "no libcamera camera '" + id +
                             "' in the simulated unit (its cameras are V4L2 nodes: backend v4l2)");
  };
  d.usb = [o](const drivers::UsbDeviceId& id)
      -> drivers::Result<std::unique_ptr<drivers::UsbTransport>> {
    const auto& ps = o->sim->unit().projectors;
    bool busy = false;
    for (std::size_t j = 0; j < ps.size(); ++j) {
      if (ps[j].controller != "dlpc350" || o->dev.controllers[j] == nullptr) continue;
      auto pid = parseUsbId(ps[j].usb);
      if (!pid || !sameId(*pid, id)) continue;
      if (o->controller_open[j]) {
        busy = true;
        continue;
      }
      return std::unique_ptr<drivers::UsbTransport>(new ControllerPort(o, j));
    }
    char hex[16];
    std::snprintf(hex, sizeof hex, "%04x:%04x", id.vendor, id.product);
    if (busy)
      return drivers::fail(drivers::ErrorCode::Busy,
                           std::string("every simulated DLPC350 with USB id ") + hex + " is open");
    return drivers::fail(
        drivers::ErrorCode::NotFound,
        std::string("no simulated DLPC350 with USB id ") + hex + " in the simulated unit");
  };
  d.scanout =
      [o](const std::string& connector) -> drivers::Result<std::unique_ptr<drivers::Scanout>> {
    const auto& ps = o->sim->unit().projectors;
    for (std::size_t j = 0; j < ps.size(); ++j) {
      if (ps[j].scanout_connector != connector) continue;
      if (o->scanout_open[j])
        return drivers::fail(drivers::ErrorCode::Busy,
                             "connector " + connector + " is already driven");
      return std::unique_ptr<drivers::Scanout>(new OfficeScanout(o, j, connector));
    }
    return drivers::fail(
        drivers::ErrorCode::NotFound,
        "no connector " + connector + " in the simulated unit (its projectors' scanout_connector)");
  };
  return d;
}

}  // namespace procam::unit
