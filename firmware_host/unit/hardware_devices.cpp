#include "firmware_host/unit/hardware_devices.hpp"

#include <charconv>

#include "drivers/gpiod_chip.hpp"
#include "drivers/kms_scanout.hpp"
#include "drivers/libcamera_camera.hpp"

namespace procam::unit {

HardwareDevices realHardwareDevices() {
  HardwareDevices d;
  d.gpio_chip = [](const std::string& chip) { return drivers::openGpiodChip(chip); };
  d.v4l2_node =
      [](const std::string& path) -> drivers::Result<std::unique_ptr<drivers::V4l2Device>> {
    auto node = drivers::KernelV4l2Device::open(path);
    if (!node) return std::unexpected(node.error());
    return std::unique_ptr<drivers::V4l2Device>(std::move(*node));
  };
  d.libcamera = [](const std::string& id) -> drivers::Result<std::unique_ptr<drivers::Camera>> {
    auto cam = drivers::LibcameraCamera::open(id);
    if (!cam) return std::unexpected(cam.error());
    return std::unique_ptr<drivers::Camera>(std::move(*cam));
  };
  d.usb = [](const drivers::UsbDeviceId& id)
      -> drivers::Result<std::unique_ptr<drivers::UsbTransport>> {
    auto t = drivers::LibusbTransport::create(id);
    if (!t) return std::unexpected(t.error());
    // Opened now so that an absent controller is reported before anything runs.
    if (auto o = (*t)->open(); !o) return std::unexpected(o.error());
    return std::unique_ptr<drivers::UsbTransport>(std::move(*t));
  };
  d.scanout =
      [](const std::string& connector) -> drivers::Result<std::unique_ptr<drivers::Scanout>> {
    drivers::KmsConfig k;
    k.connector = connector;
    auto s = drivers::KmsScanout::open(k);
    if (!s) return std::unexpected(s.error());
    return std::unique_ptr<drivers::Scanout>(std::move(*s));
  };
  return d;
}

std::expected<LineSpec, std::string> parseLineSpec(const std::string& spec) {
  const auto colon = spec.rfind(':');
  LineSpec out;
  if (colon == std::string::npos || colon == 0)
    return std::unexpected("'" + spec + "': expected CHIP:OFFSET (gpiochip0:17)");
  out.chip = spec.substr(0, colon);
  const char* first = spec.data() + colon + 1;
  const char* last = spec.data() + spec.size();
  auto [end, ec] = std::from_chars(first, last, out.offset);
  if (ec != std::errc() || end != last || first == last)
    return std::unexpected("'" + spec +
                           "': expected CHIP:OFFSET with a line number (gpiochip0:17)");
  return out;
}

std::expected<drivers::UsbDeviceId, std::string> parseUsbId(const std::string& spec) {
  drivers::UsbDeviceId id;
  const auto colon = spec.find(':');
  auto hex = [&](std::size_t from, std::size_t to, std::uint16_t& v) {
    const char* first = spec.data() + from;
    const char* last = spec.data() + to;
    auto [end, ec] = std::from_chars(first, last, v, 16);
    return ec == std::errc() && end == last && to - from == 4;
  };
  if (colon == std::string::npos || !hex(0, colon, id.vendor) ||
      !hex(colon + 1, spec.size(), id.product))
    return std::unexpected("'" + spec + "': expected VVVV:PPPP in hex (0451:6401)");
  return id;
}

}  // namespace procam::unit
