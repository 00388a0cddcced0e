#pragma once
// UsbTransport over libusb-1.0 raw interrupt transfers (no hidraw, so no report-ID byte): finds
// the device by vendor and product id (and, when given, serial number), detaches the kernel's HID
// driver, claims interface 0. A device that went away is closed; open() enumerates again, so a
// replugged controller (on any port) is found.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/usb_transport.hpp"

struct libusb_context;
struct libusb_device_handle;

namespace procam::drivers {

struct UsbDeviceId {
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;
  std::string serial;  // empty: the first matching device
  std::uint8_t endpoint_out = 0x01;
  std::uint8_t endpoint_in = 0x81;
  int interface_number = 0;
  std::string label = "USB device";  // for messages: "DLPC350"
};

// One line per matching device: "bus 1 port 3 0451:6401 serial 1234" (for `procam devices`).
struct UsbDeviceInfo {
  int bus = 0;
  int port = 0;
  std::uint16_t vendor = 0, product = 0;
  std::string serial;   // empty when the device could not be opened to read it
  std::string problem;  // "permission denied (udev rule missing?)" when it could not be opened
};

class LibusbTransport final : public UsbTransport {
 public:
  // Creates the libusb context; the device is opened by open().
  static Result<std::unique_ptr<LibusbTransport>> create(UsbDeviceId id);
  ~LibusbTransport() override;
  LibusbTransport(const LibusbTransport&) = delete;
  LibusbTransport& operator=(const LibusbTransport&) = delete;

  Result<void> open() override;
  void close() override;
  bool isOpen() const override { return handle_ != nullptr; }
  Result<void> write(const UsbReport& report, sched::Nanos timeout) override;
  Result<void> read(UsbReport& report, sched::Nanos timeout) override;
  std::string describe() const override;

  // Every attached device with the id's vendor and product.
  Result<std::vector<UsbDeviceInfo>> list();

 private:
  LibusbTransport(libusb_context* ctx, UsbDeviceId id) : ctx_(ctx), id_(std::move(id)) {}
  Result<void> transfer(std::uint8_t endpoint, std::uint8_t* data, sched::Nanos timeout,
                        const char* what);

  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  UsbDeviceId id_;
  std::string where_;  // "bus 1 port 3" of the open device
  bool reattach_kernel_driver_ = false;
};

}  // namespace procam::drivers
