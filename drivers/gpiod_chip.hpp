#pragma once
// GpioChip on libgpiod 1.6 (Debian 12), through its C++ binding. Lines are requested once and
// kept; outputs of a group are one gpiod::line_bulk so set() is one
// GPIOHANDLE_SET_LINE_VALUES ioctl. The binding throws: every call is caught here.
//
// Real-time notes: line::set_value() builds a temporary line_bulk (a std::vector) per call, so
// set() uses line_bulk::set_values() with a value vector allocated at request time instead. poll()
// uses ::poll() on the event fd (line::event_wait() allocates) and then event_read().
// Event timestamps are CLOCK_MONOTONIC from Linux 5.7 on (older kernels: CLOCK_REALTIME).
#include <memory>
#include <string>
#include <vector>

#include "drivers/gpio.hpp"

namespace procam::drivers {

// `device`: "/dev/gpiochip0", "gpiochip0", or a chip label.
Result<std::unique_ptr<GpioChip>> openGpiodChip(const std::string& device);

struct GpioLineInfo {
  unsigned offset = 0;
  std::string name, consumer;
  bool used = false, output = false;
};
struct GpioChipInfo {
  std::string name, label, path;
  unsigned lines = 0;
  std::vector<GpioLineInfo> line_info;
  std::string problem;  // "permission denied on /dev/gpiochip0 (udev rule / gpio group?)"
};
// Every /dev/gpiochip* (for `procam devices`).
std::vector<GpioChipInfo> listGpioChips();

}  // namespace procam::drivers
