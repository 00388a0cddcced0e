#pragma once
// A USB HID-style report pipe: 64-byte interrupt transfers OUT and IN. The libusb backend
// (libusb_transport.hpp) implements it for a real controller; hw/sim's simulated DLPC350 implements
// it too and parses the same bytes, so the driver above runs unchanged in tests.
#include <array>
#include <cstdint>
#include <string>

#include "drivers/error.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

using UsbReport = std::array<std::uint8_t, 64>;

class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  // Finds and opens the device (again, after an unplug). NotFound while it is absent.
  virtual Result<void> open() = 0;
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  // Timeout on a write or a read that found nothing; Disconnected when the device went away
  // (the transport is then closed and open() must be called again).
  virtual Result<void> write(const UsbReport& report, sched::Nanos timeout) = 0;
  virtual Result<void> read(UsbReport& report, sched::Nanos timeout) = 0;
  // "DLPC350 0451:6401 on bus 1 port 3" for messages.
  virtual std::string describe() const = 0;
};

}  // namespace procam::drivers
