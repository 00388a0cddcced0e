#pragma once
// Whether this machine has what hw/units/lc4500.yaml needs: a GPIO chip, a V4L2 node and a
// DLPC350 on USB (0451:6401, read from sysfs, so no permission is needed to look).
#include <filesystem>
#include <fstream>
#include <string>

namespace procam::test {

inline bool anyDevNode(const std::string& prefix) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

inline bool usbDevicePresent(const std::string& vendor, const std::string& product) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/sys/bus/usb/devices", ec)) {
    std::ifstream v(e.path() / "idVendor"), p(e.path() / "idProduct");
    std::string vs, ps;
    if (v >> vs && p >> ps && vs == vendor && ps == product) return true;
  }
  return false;
}

inline bool lc4500DevicesPresent() {
  return anyDevNode("gpiochip") && anyDevNode("video") && usbDevicePresent("0451", "6401");
}

}  // namespace procam::test
