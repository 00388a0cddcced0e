#pragma once
// Where hardware mode gets its devices: one opener per kind of device a unit description names
// (GPIO chip, V4L2 node, libcamera camera, USB controller, KMS connector). realHardwareDevices()
// opens the kernel's devices through the real drivers; a test points the same openers at hw/sim's
// protocol-level simulated devices (SimGpioChip, SimV4l2Device, SimDlpc350), so everything above
// the device seam (the drivers, the unit, the executive) is the code that runs on a unit.
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <string>

#include "drivers/camera.hpp"
#include "drivers/gpio.hpp"
#include "drivers/libusb_transport.hpp"
#include "drivers/scanout.hpp"
#include "drivers/usb_transport.hpp"
#include "drivers/v4l2_device.hpp"

namespace procam::unit {

struct HardwareDevices {
  // `chip`: as the unit file writes it before the colon ("gpiochip0").
  std::function<drivers::Result<std::unique_ptr<drivers::GpioChip>>(const std::string& chip)>
      gpio_chip;
  // A V4L2 node ("/dev/video0"); the V4L2 camera driver runs on top of it.
  std::function<drivers::Result<std::unique_ptr<drivers::V4l2Device>>(const std::string& path)>
      v4l2_node;
  // A libcamera camera by id ("" the first).
  std::function<drivers::Result<std::unique_ptr<drivers::Camera>>(const std::string& id)> libcamera;
  // The USB pipe of a projector controller; the DLPC350 driver runs on top of it.
  std::function<drivers::Result<std::unique_ptr<drivers::UsbTransport>>(
      const drivers::UsbDeviceId& id)>
      usb;
  // The video output a projector's frames go out on ("HDMI-A-1").
  std::function<drivers::Result<std::unique_ptr<drivers::Scanout>>(const std::string& connector)>
      scanout;
};

// The kernel's devices: libgpiod, /dev/video*, libcamera, libusb, KMS dumb-buffer scanout.
HardwareDevices realHardwareDevices();

// "gpiochip0:17" -> {"gpiochip0", 17}. The unit file's reader has checked the form already.
struct LineSpec {
  std::string chip;
  unsigned offset = 0;
};
std::expected<LineSpec, std::string> parseLineSpec(const std::string& spec);
// "0451:6401" -> vendor and product.
std::expected<drivers::UsbDeviceId, std::string> parseUsbId(const std::string& spec);

}  // namespace procam::unit
