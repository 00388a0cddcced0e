// Hardware mode against hw/sim's protocol-level simulated devices: the unit description
// hw/units/lc4500.yaml opened through HardwareDevices pointed at a simulated GPIO chip (frame-start
// pulses of a projector running 100 ppm fast, the camera's trigger wired to a simulated sensor),
// a simulated V4L2 node, a simulated DLPC350 and an in-memory scanout, on the lockstep clock. So
// the code under test is the real one from the drivers up: GpioEdgeSource, GpioTriggerSink,
// V4l2Camera, FrameMatcher, Dlpc350, the hardware unit's task table and scanout hand-off.
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "firmware_host/daemon/hardware_run.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "hw/sim/sim_dlpc350.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/sim/sim_triggered_camera.hpp"
#include "hw/sim/sim_v4l2_device.hpp"
#include "hw/unit_description.hpp"
#include "sched/frame_grid.hpp"
#include "sched/simulated_clock.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

using sched::Nanos;

constexpr unsigned kFrameStartLine = 17;  // lc4500.yaml: gpiochip0:17
constexpr unsigned kTriggerLine = 22;     // lc4500.yaml: gpiochip0:22
constexpr unsigned kSensorInput = 40;     // the camera's trigger input, wired from line 22
constexpr std::uint32_t kTriggerControl = V4L2_CID_CAMERA_CLASS_BASE + 0x100;
const Nanos kProjectorPeriod{16'668'334};  // 60 Hz, 100 ppm slow: the lock must follow it
const Nanos kFirstEdgeAfterRequest{3'300'000};

// The unit owns what the openers return; the test keeps the devices and hands out forwarding
// handles, as a kernel hands out file descriptors to devices it keeps.
// The projector runs from the start; the kernel queues its frame-start edges once the line is
// requested, so the pulses the test can see start after the request.
class ChipHandle final : public drivers::GpioChip {
 public:
  ChipHandle(hw::sim::SimGpioChip& c, std::function<void(unsigned)> on_edges)
      : c_(c), on_edges_(std::move(on_edges)) {}
  drivers::Result<std::unique_ptr<drivers::GpioOutputs>> requestOutputs(
      const drivers::OutputRequest& r) override {
    return c_.requestOutputs(r);
  }
  drivers::Result<std::unique_ptr<drivers::GpioEdgeInput>> requestEdges(
      const drivers::EdgeRequest& r) override {
    auto in = c_.requestEdges(r);
    if (in) on_edges_(r.line);
    return in;
  }
  unsigned lineCount() const override { return c_.lineCount(); }
  std::string describe() const override { return c_.describe(); }

 private:
  hw::sim::SimGpioChip& c_;
  std::function<void(unsigned)> on_edges_;
};

// A V4L2 file on the simulated node whose sensor turns the trigger edges seen so far into frames
// whenever the driver looks for one (on a unit the sensor does that by itself).
class SensorNode final : public drivers::V4l2Device {
 public:
  SensorNode(std::unique_ptr<drivers::V4l2Device> file, hw::sim::SimTriggeredCamera& sensor)
      : file_(std::move(file)), sensor_(sensor) {}
  int ioctl(unsigned long request, void* arg) override {
    if (request == VIDIOC_DQBUF) sensor_.service();
    return file_->ioctl(request, arg);
  }
  void* mmap(std::size_t length, off_t offset) override { return file_->mmap(length, offset); }
  void munmap(void* address, std::size_t length) override { file_->munmap(address, length); }
  int poll(Nanos timeout) override {
    sensor_.service();
    return file_->poll(timeout);
  }
  std::string describe() const override { return file_->describe(); }

 private:
  std::unique_ptr<drivers::V4l2Device> file_;
  hw::sim::SimTriggeredCamera& sensor_;
};

// A video output that keeps what it was given. There is no simulated KMS device (docs/drivers.md),
// and a scanout at this seam is only "bytes out at a vblank".
struct ScreenLog {
  std::mutex mu;
  std::uint64_t frames = 0;
  std::set<std::vector<std::uint8_t>> distinct;
};
class MemoryScanout final : public drivers::Scanout {
 public:
  MemoryScanout(std::uint32_t w, std::uint32_t h, ScreenLog& log) : w_(w), h_(h), log_(log) {}
  drivers::Result<drivers::Presented> present(const drivers::PackedFrameView& f, Nanos) override {
    std::lock_guard lk(log_.mu);
    log_.distinct.emplace(f.pixels.begin(), f.pixels.end());
    return drivers::Presented{log_.frames++, 0, {}};
  }
  std::uint32_t width() const override { return w_; }
  std::uint32_t height() const override { return h_; }
  double refreshHz() const override { return 60; }
  std::string describe() const override { return "memory scanout"; }

 private:
  std::uint32_t w_, h_;
  ScreenLog& log_;
};

struct SimulatedHardware {
  sched::SimulatedClock clock;
  hw::sim::SimGpioChip chip{clock, [] {
                              hw::sim::SimGpioConfig g;
                              g.name = "gpiochip0";
                              g.lines = 64;
                              g.output_latency = Nanos(3'000);
                              g.output_jitter = Nanos(2'000);
                              g.history_limit = 0;
                              return g;
                            }()};
  hw::sim::SimV4l2Device node{[] {
    hw::sim::SimV4l2Config v;
    v.name = "/dev/video0";
    v.modes = {{V4L2_PIX_FMT_GREY, 1280, 1024, 150}};
    v.trigger_control = kTriggerControl;
    return v;
  }()};
  std::unique_ptr<hw::sim::SimTriggeredCamera> sensor;
  hw::sim::SimDlpc350 dlpc{clock};
  ScreenLog screen;
  std::vector<std::string> opened;  // what the unit asked for, in order

  SimulatedHardware() {
    chip.connect(kTriggerLine, kSensorInput);
    hw::sim::SimTriggeredCameraConfig s;
    s.trigger_line = kSensorInput;
    s.latency = Nanos(15'000);  // with the GPIO's 3-5 us: inside lc4500.yaml's 5-40 us
    s.jitter = Nanos(10'000);
    sensor = hw::sim::SimTriggeredCamera::create(chip, node, s).value();
  }
  int projector_frames = 0;  // frame-start pulses once the unit listens (0: projector off)
  sched::TimePoint first_edge{};
  void projectorRuns(int frames) { projector_frames = frames; }
  void startPulses(unsigned line) {
    if (line != kFrameStartLine || projector_frames == 0) return;
    first_edge = clock.now() + kFirstEdgeAfterRequest;
    chip.drivePulses(kFrameStartLine, first_edge, kProjectorPeriod, projector_frames,
                     Nanos(100'000));
  }
  unit::HardwareDevices devices() {
    unit::HardwareDevices d;
    d.gpio_chip =
        [this](const std::string& name) -> drivers::Result<std::unique_ptr<drivers::GpioChip>> {
      opened.push_back("gpio " + name);
      if (name != "gpiochip0") return drivers::fail(drivers::ErrorCode::NotFound, "no " + name);
      return std::make_unique<ChipHandle>(chip, [this](unsigned line) { startPulses(line); });
    };
    d.v4l2_node =
        [this](const std::string& path) -> drivers::Result<std::unique_ptr<drivers::V4l2Device>> {
      opened.push_back("v4l2 " + path);
      if (path != "/dev/video0") return drivers::fail(drivers::ErrorCode::NotFound, "no " + path);
      return std::make_unique<SensorNode>(node.open(), *sensor);
    };
    d.libcamera = [](const std::string& id) -> drivers::Result<std::unique_ptr<drivers::Camera>> {
      return drivers::fail(drivers::ErrorCode::NotFound, "no libcamera camera " + id);
    };
    d.usb = [this](const drivers::UsbDeviceId& id)
        -> drivers::Result<std::unique_ptr<drivers::UsbTransport>> {
      opened.push_back("usb " + std::to_string(id.vendor) + ":" + std::to_string(id.product));
      return dlpc.port();
    };
    d.scanout =
        [this](const std::string& connector) -> drivers::Result<std::unique_ptr<drivers::Scanout>> {
      opened.push_back("scanout " + connector);
      return std::make_unique<MemoryScanout>(912, 1140, screen);
    };
    return d;
  }
};

hw::UnitDescription lc4500() {
  return hw::loadUnitFile((test::sourceDir() / "hw/units/lc4500.yaml").string()).value();
}

// Slot k of the projector's own frame that contains `t` (and whether it was inside the pulses).
struct ProjectorSlot {
  std::int64_t frame = 0;
  Nanos into_frame{0};
};
ProjectorSlot projectorSlotAt(sched::TimePoint first_edge, sched::TimePoint t) {
  const std::int64_t since = (t - first_edge).count();
  const std::int64_t f = since / kProjectorPeriod.count();
  return {f, Nanos(since - f * kProjectorPeriod.count())};
}

TEST(HardwareUnit, OpensTheUnitsDevicesThroughTheRealDrivers) {
  SimulatedHardware sim;
  auto hu =
      unit::HardwareUnit::open(lc4500(), sim.clock, sim.devices(),
                               unit::HardwareUnitOptions{.v4l2_trigger_control = kTriggerControl});
  ASSERT_TRUE(hu.has_value()) << hu.error();
  // One chip (frame start and trigger on gpiochip0), the controller, the scanout, the camera.
  EXPECT_EQ(sim.opened, (std::vector<std::string>{"gpio gpiochip0", "usb 1105:25601",
                                                  "scanout HDMI-A-1", "v4l2 /dev/video0"}));
  EXPECT_EQ((*hu)->devices().size(), 4u);
  // The DLPC350 driver programmed the plan's sequence over the USB bytes and started it: 24
  // one-bit planes from the video port, VSYNC-triggered, 694 us each (FACTS.md working order).
  EXPECT_EQ(sim.dlpc.lut().size(), 24u);
  EXPECT_EQ(sim.dlpc.periodUs(), 694u);
  EXPECT_EQ(sim.dlpc.exposureUs(), 694u);
  EXPECT_EQ(sim.dlpc.triggerMode(), 0u);
  EXPECT_EQ(sim.dlpc.displayMode(), 1u);
  // The V4L2 driver switched the sensor to external trigger with the vendor control.
  EXPECT_EQ(sim.node.control(kTriggerControl), 1);
  EXPECT_TRUE(sim.node.streaming());
}

TEST(HardwareUnit, RefusesNamingEveryMissingDevice) {
  SimulatedHardware sim;
  hw::UnitDescription u = lc4500();
  u.cameras[0].device = "/dev/video7";
  u.projectors[0].frame_start_line = "gpiochip3:17";
  auto devices = sim.devices();
  devices.usb =
      [](const drivers::UsbDeviceId&) -> drivers::Result<std::unique_ptr<drivers::UsbTransport>> {
    return drivers::fail(drivers::ErrorCode::NotFound, "DLPC350: not attached");
  };
  auto hu = unit::HardwareUnit::open(
      u, sim.clock, devices, unit::HardwareUnitOptions{.v4l2_trigger_control = kTriggerControl});
  ASSERT_FALSE(hu.has_value());
  const std::string& e = hu.error();
  EXPECT_NE(e.find("3 device problem(s)"), std::string::npos) << e;
  EXPECT_NE(e.find("projectors[0] 'lc4500' frame_start_line 'gpiochip3:17': no gpiochip3: "
                   "expected GPIO chip gpiochip3"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("projectors[0] 'lc4500' usb '0451:6401': DLPC350: not attached: expected"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("cameras[0] 'cam0' device '/dev/video7': no /dev/video7: expected the camera's "
                   "V4L2 capture node"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("lc4500.yaml: "), std::string::npos) << e;
}

TEST(HardwareUnit, RefusesAnExternalTriggerWithoutTheVendorControl) {
  SimulatedHardware sim;
  auto hu = unit::HardwareUnit::open(lc4500(), sim.clock, sim.devices());
  ASSERT_FALSE(hu.has_value());
  EXPECT_NE(hu.error().find("cameras[0] 'cam0' device '/dev/video0'"), std::string::npos)
      << hu.error();
  EXPECT_NE(hu.error().find("trigger_control"), std::string::npos) << hu.error();
}

TEST(HardwareUnit, RunsTheTaskTableLockedToTheProjectorsFrames) {
  constexpr std::int64_t kFrames = 240;
  SimulatedHardware sim;
  sim.projectorRuns(kFrames + 20);
  auto opened =
      unit::HardwareUnit::open(lc4500(), sim.clock, sim.devices(),
                               unit::HardwareUnitOptions{.v4l2_trigger_control = kTriggerControl});
  ASSERT_TRUE(opened.has_value()) << opened.error();
  unit::HardwareUnit& hu = **opened;
  const sched::SlotPlan& plan = hu.plan();

  std::vector<unit::MatchedCapture> caps;
  unit::RunHooks hooks;
  hooks.on_capture = [&](const unit::MatchedCapture& c) { caps.push_back(c); };
  int diagnostics = 0;
  hooks.on_diagnostics = [&](const unit::UnitStats&) { ++diagnostics; };
  ASSERT_TRUE(hu.run(kFrames, hooks).has_value());
  const unit::UnitStats s = hu.stats();
  const unit::HardwareCounters hc = hu.counters();

  // The executive locked onto the projector's edges and every frame's triggers went out.
  EXPECT_EQ(s.last_run.lock_state, sched::LockState::Locked);
  std::uint64_t planned = 0;
  for (std::int64_t f = 0; f < kFrames; ++f) planned += plan.frame(f).triggers.size();
  EXPECT_EQ(s.triggers, planned);
  EXPECT_EQ(hc.trigger_pulses, planned);
  EXPECT_GE(hc.frame_edges, static_cast<std::uint64_t>(kFrames - 2));
  EXPECT_EQ(hc.trigger_write_errors, 0u);
  EXPECT_EQ(diagnostics, static_cast<int>(kFrames / 30));

  // The GPIO line really pulsed once per trigger (rising edges on the simulated chip).
  int rising = 0;
  for (const auto& t : sim.chip.transitions(kTriggerLine)) rising += t.level ? 1 : 0;
  EXPECT_EQ(static_cast<std::uint64_t>(rising), planned);

  // Every trigger came back as one frame through the V4L2 driver and the matcher; those after
  // the lock locked are valid, none late or unmatched, none missed.
  EXPECT_EQ(s.captures, planned);
  EXPECT_EQ(caps.size(), planned);
  EXPECT_EQ(s.invalid_late, 0u);
  EXPECT_EQ(s.invalid_unmatched, 0u);
  EXPECT_EQ(s.missed_triggers, 0u);
  EXPECT_EQ(s.captures_valid + s.invalid_unlocked, s.captures);
  EXPECT_GT(s.captures_valid, planned * 3 / 4);

  // Truth: each valid capture's exposure lies inside its slot on the projector's own clock
  // (100 ppm off the nominal), as the projector's frame-start pulses define it.
  const double slot_ns = static_cast<double>(kProjectorPeriod.count()) / plan.slots_per_frame;
  int checked = 0;
  for (const auto& c : caps) {
    if (!c.valid) continue;
    const ProjectorSlot ps = projectorSlotAt(sim.first_edge, c.exposure_start);
    const double start = static_cast<double>(ps.into_frame.count());
    const double end = start + static_cast<double>(c.exposure.count());
    EXPECT_GE(start, c.slot * slot_ns) << "frame " << c.frame << " slot " << c.slot;
    EXPECT_LE(end, (c.slot + 1) * slot_ns) << "frame " << c.frame << " slot " << c.slot;
    EXPECT_FALSE(c.image.empty());
    EXPECT_EQ(c.image.cols, 1280);
    ++checked;
  }
  EXPECT_EQ(static_cast<std::uint64_t>(checked), s.captures_valid);

  // The display: one request a frame; each went out or is counted as kept. What went out is the
  // composer's packed frame of one of the plan's slot lists, bit k of each word in byte k / 8.
  EXPECT_EQ(s.presents + s.present_repeats, static_cast<std::uint64_t>(kFrames));
  EXPECT_GT(s.presents, 0u);
  EXPECT_EQ(hc.scanout_errors, 0u);
  auto truth = unit::CpuFrameComposer::create({cv::Size(912, 1140)}, plan.code_patterns,
                                              hu.unit().plan.references)
                   .value();
  std::set<std::vector<std::uint8_t>> expected;
  for (const auto& fp : plan.frames) {
    const cv::Mat words = truth.compose(0, fp.projectors[0]).value();
    std::vector<std::uint8_t> bytes;
    for (int y = 0; y < words.rows; ++y)
      for (int x = 0; x < words.cols; ++x) {
        const auto w = static_cast<std::uint32_t>(words.at<std::int32_t>(y, x));
        for (int b = 0; b < 3; ++b) bytes.push_back(static_cast<std::uint8_t>(w >> (8 * b)));
      }
    expected.insert(std::move(bytes));
  }
  std::lock_guard lk(sim.screen.mu);
  EXPECT_EQ(sim.screen.frames, s.presents);
  ASSERT_FALSE(sim.screen.distinct.empty());
  for (const auto& shown : sim.screen.distinct) EXPECT_TRUE(expected.count(shown) == 1);
}

TEST(HardwareRun, TimingAndScanModesOnTheSimulatedDevices) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("procam_hardware_sim_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string unit_file = (test::sourceDir() / "hw/units/lc4500.yaml").string();
  {
    SimulatedHardware sim;
    sim.projectorRuns(200);
    host::HardwareRunOptions o;
    o.unit_file = unit_file;
    o.mode = "timing";
    o.duration = Nanos(2'000'000'000);
    o.out_dir = out;
    o.trigger_control = kTriggerControl;
    EXPECT_EQ(host::runHardware(o, sim.devices(), sim.clock), 0);
    EXPECT_FALSE(std::filesystem::exists(out)) << "timing mode writes nothing";
  }
  {
    // No frame-start edges: the lock never locks, and the run says so with a failure.
    SimulatedHardware sim;
    host::HardwareRunOptions o;
    o.unit_file = unit_file;
    o.mode = "timing";
    o.duration = Nanos(500'000'000);
    o.trigger_control = kTriggerControl;
    EXPECT_EQ(host::runHardware(o, sim.devices(), sim.clock), 1);
  }
  {
    SimulatedHardware sim;
    sim.projectorRuns(400);
    host::HardwareRunOptions o;
    o.unit_file = unit_file;
    o.mode = "scan";
    o.out_dir = out;
    o.trigger_control = kTriggerControl;
    EXPECT_EQ(host::runHardware(o, sim.devices(), sim.clock), 0);
    std::ifstream in(out / "report.md");
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("Code sets decoded: "), std::string::npos) << text.str();
    EXPECT_NE(text.str().find("camera cam0: "), std::string::npos) << text.str();
  }
  {
    // Run without a calibration shows the test card (converted to the composer's grey) while
    // the hidden scanning goes on: the scanout sees more than one distinct frame.
    SimulatedHardware sim;
    sim.projectorRuns(200);
    host::HardwareRunOptions o;
    o.unit_file = unit_file;
    o.mode = "run";
    o.frames = 60;
    o.out_dir = out;
    o.trigger_control = kTriggerControl;
    EXPECT_EQ(host::runHardware(o, sim.devices(), sim.clock), 0);
    std::lock_guard lk(sim.screen.mu);
    EXPECT_GE(sim.screen.frames, 50u);
    EXPECT_GE(sim.screen.distinct.size(), 2u);
  }
  {
    SimulatedHardware sim;
    host::HardwareRunOptions o;
    o.unit_file = unit_file;
    o.mode = "calibrate";
    EXPECT_EQ(host::runHardware(o, sim.devices(), sim.clock), 2);
  }
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace procam
