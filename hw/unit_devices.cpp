#include <algorithm>
#include <cctype>
#include <string_view>

#include "hw/unit_defaults.hpp"
#include "hw/unit_description_sections.hpp"

namespace procam::hw {
namespace {

bool isHex4(std::string_view s) {
  return s.size() == 4 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isxdigit(c) != 0; });
}

bool isUsbId(const std::string& s) {
  return s.size() == 9 && s[4] == ':' && isHex4(std::string_view(s).substr(0, 4)) &&
         isHex4(std::string_view(s).substr(5));
}

// CHIP:OFFSET as libgpiod names lines: a chip name or path, then the line offset on that chip.
bool isGpioLine(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) return false;
  const std::string_view chip = std::string_view(s).substr(0, colon);
  const std::string_view offset = std::string_view(s).substr(colon + 1);
  const bool chip_ok = std::all_of(chip.begin(), chip.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '/';
  });
  const bool offset_ok =
      offset.size() <= 4 &&
      std::all_of(offset.begin(), offset.end(), [](char c) { return c >= '0' && c <= '9'; });
  return chip_ok && offset_ok && std::stoi(std::string(offset)) <= 1023;
}

bool isConnector(const std::string& s) {
  return s.size() <= 32 && std::all_of(s.begin(), s.end(), [](unsigned char c) {
           return std::isalnum(c) || c == '-' || c == '_';
         });
}

constexpr const char* kGpioExpected =
    "a GPIO line CHIP:OFFSET such as gpiochip0:17 (offset 0 to "
    "1023), or \"\" when not wired";

void readGpio(MapReader& m, std::string_view key, std::string& out) {
  if (m.string(key, out, kGpioExpected) && !out.empty() && !isGpioLine(out)) {
    m.reject(key, kGpioExpected);
    out.clear();
  }
}

void readName(MapReader& m, std::string& out) {
  if (m.string("name", out, kNameExpected, true) && !isName(out)) m.reject("name", kNameExpected);
}

}  // namespace

void readProjector(MapReader& m, ProjectorDescription& d, sched::ProjectorTiming& timing) {
  readName(m, d.name);
  m.integer("width", d.width, 1, 16384, true);
  m.integer("height", d.height, 1, 16384, true);
  m.choice("controller", d.controller,
           std::vector<std::string>(std::begin(kControllers), std::end(kControllers)));
  timing = controllerPreset(d.controller).value_or(sched::ProjectorTiming{});
  timing.name = d.name;
  constexpr const char* kUsbExpected =
      "a USB id VVVV:PPPP in hex such as 0451:6401, or \"\" when not controlled over USB";
  if (m.string("usb", d.usb, kUsbExpected) && !d.usb.empty() && !isUsbId(d.usb)) {
    m.reject("usb", kUsbExpected);
    d.usb.clear();
  }
  readGpio(m, "frame_start_line", d.frame_start_line);
  constexpr const char* kConnectorExpected =
      "a KMS connector name such as HDMI-A-1 (letters, digits, '-', '_'), or \"\"";
  if (m.string("scanout_connector", d.scanout_connector, kConnectorExpected) &&
      !isConnector(d.scanout_connector)) {
    m.reject("scanout_connector", kConnectorExpected);
    d.scanout_connector.clear();
  }
  // Overrides of the controller preset.
  m.integer("max_planes_per_frame", timing.max_planes_per_frame, 1,
            controllerPlaneLimit(d.controller));
  m.micros("min_plane_exposure_us", timing.min_plane_exposure, 0, 1e6);
  m.micros("plane_exposure_us", timing.plane_exposure, 0, 1e6);
  m.micros("min_dark_gap_us", timing.min_dark_gap, 0, 1e6);
  const bool lo = m.number("min_frame_rate_hz", timing.min_frame_rate_hz, 1, 1000);
  const bool hi = m.number("max_frame_rate_hz", timing.max_frame_rate_hz, 1, 1000);
  if ((lo || hi) && timing.min_frame_rate_hz > timing.max_frame_rate_hz)
    m.reject(hi ? "max_frame_rate_hz" : "min_frame_rate_hz",
             "max_frame_rate_hz at least min_frame_rate_hz (" +
                 formatNumber(timing.min_frame_rate_hz) + " to " +
                 formatNumber(timing.max_frame_rate_hz) + " Hz given)");
  m.finish();
}

void readCamera(MapReader& m, const sched::UnitTiming& t, CameraDescription& d,
                sched::CameraTiming& timing) {
  readName(m, d.name);
  timing.name = d.name;
  m.integer("width", d.width, 1, 16384, true);
  m.integer("height", d.height, 1, 16384, true);
  m.choice("backend", d.backend, {"v4l2", "libcamera", "sim"}, true);
  if (d.backend == "v4l2") {
    constexpr const char* kExpected = "a V4L2 device path such as /dev/video0";
    if (m.string("device", d.device, kExpected, true) && d.device.rfind("/dev/", 0) != 0)
      m.reject("device", kExpected);
  } else if (d.backend == "libcamera") {
    constexpr const char* kExpected = "a libcamera camera id (cam --list shows them)";
    if (m.string("device", d.device, kExpected, true) && d.device.empty())
      m.reject("device", kExpected);
  } else {
    m.string("device", d.device, "a simulated camera's name, or \"\"");
  }
  readGpio(m, "trigger_line", d.trigger_line);
  m.choice("pixel_format", d.pixel_format, {"GREY", "Y16", "YUYV"});
  m.number("gain", d.gain, 0.1, 64);

  m.number("max_fps", timing.max_fps, 0.1, 100000, true);
  m.micros("readout_us", timing.readout, 0, 1e6);
  m.micros("min_exposure_us", timing.min_exposure, 0, 1e6);
  m.micros("max_exposure_us", timing.max_exposure, 0, 1e6);
  if (m.micros("exposure_us", timing.exposure, 0.001, 1e6, true) &&
      sched::toMicros(timing.exposure) > slotMicros(t))
    m.reject("exposure_us", "at most one slot, " + formatNumber(slotMicros(t)) + " us at " +
                                formatNumber(t.frame_rate_hz) + " Hz with " +
                                std::to_string(t.slots_per_frame) +
                                " slots: a capture sees one plane");
  if (timing.min_exposure > timing.max_exposure)
    m.reject("max_exposure_us", "max_exposure_us at least min_exposure_us (" +
                                    formatNumber(sched::toMicros(timing.min_exposure)) + " us)");
  m.micros("trigger_latency_min_us", timing.trigger_latency_min, 0, 1e6);
  m.micros("trigger_latency_max_us", timing.trigger_latency_max, 0, 1e6);
  if (timing.trigger_latency_min > timing.trigger_latency_max)
    m.reject("trigger_latency_max_us",
             "trigger_latency_max_us at least trigger_latency_min_us (" +
                 formatNumber(sched::toMicros(timing.trigger_latency_min)) + " us)");
  m.finish();
}

}  // namespace procam::hw
