#include "drivers/libusb_transport.hpp"

#include <libusb-1.0/libusb.h>

#include <algorithm>
#include <cstdio>

namespace procam::drivers {
namespace {

std::string hex4(std::uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

ErrorCode codeFor(int rc) {
  switch (rc) {
    case LIBUSB_ERROR_NO_DEVICE:
      return ErrorCode::Disconnected;
    case LIBUSB_ERROR_NOT_FOUND:
      return ErrorCode::NotFound;
    case LIBUSB_ERROR_ACCESS:
      return ErrorCode::Permission;
    case LIBUSB_ERROR_TIMEOUT:
      return ErrorCode::Timeout;
    case LIBUSB_ERROR_BUSY:
      return ErrorCode::Busy;
    default:
      return ErrorCode::Io;
  }
}

// libusb treats a timeout of 0 as "forever"; a caller asking for 0 means "only what is there".
unsigned timeoutMs(sched::Nanos t) {
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(t).count();
  return static_cast<unsigned>(std::clamp<long long>(ms, 1, 60'000));
}

std::string readSerial(libusb_device_handle* h, const libusb_device_descriptor& d) {
  if (d.iSerialNumber == 0) return {};
  unsigned char buf[128];
  const int n = libusb_get_string_descriptor_ascii(h, d.iSerialNumber, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<std::size_t>(n))
               : std::string();
}

}  // namespace

Result<std::unique_ptr<LibusbTransport>> LibusbTransport::create(UsbDeviceId id) {
  libusb_context* ctx = nullptr;
  const int rc = libusb_init(&ctx);
  if (rc != 0)
    return fail(codeFor(rc), id.label + ": libusb_init failed: " + libusb_error_name(rc));
  return std::unique_ptr<LibusbTransport>(new LibusbTransport(ctx, std::move(id)));
}

LibusbTransport::~LibusbTransport() {
  close();
  if (ctx_ != nullptr) libusb_exit(ctx_);
}

std::string LibusbTransport::describe() const {
  std::string s = id_.label + " " + hex4(id_.vendor) + ":" + hex4(id_.product);
  if (!id_.serial.empty()) s += " serial " + id_.serial;
  if (!where_.empty()) s += " on " + where_;
  return s;
}

Result<std::vector<UsbDeviceInfo>> LibusbTransport::list() {
  libusb_device** devs = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &devs);
  if (n < 0)
    return fail(codeFor(static_cast<int>(n)), describe() + ": listing USB devices failed: " +
                                                  libusb_error_name(static_cast<int>(n)));
  std::vector<UsbDeviceInfo> out;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(devs[i], &d) != 0) continue;
    if (d.idVendor != id_.vendor || d.idProduct != id_.product) continue;
    UsbDeviceInfo info{libusb_get_bus_number(devs[i]),
                       libusb_get_port_number(devs[i]),
                       d.idVendor,
                       d.idProduct,
                       {},
                       {}};
    libusb_device_handle* h = nullptr;
    const int rc = libusb_open(devs[i], &h);
    if (rc == 0) {
      info.serial = readSerial(h, d);
      libusb_close(h);
    } else {
      info.problem = rc == LIBUSB_ERROR_ACCESS
                         ? "permission denied (install the udev rule for this device)"
                         : std::string("cannot open: ") + libusb_error_name(rc);
    }
    out.push_back(std::move(info));
  }
  libusb_free_device_list(devs, 1);
  return out;
}

Result<void> LibusbTransport::open() {
  if (handle_ != nullptr) return {};
  libusb_device** devs = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &devs);
  if (n < 0)
    return fail(codeFor(static_cast<int>(n)), describe() + ": listing USB devices failed: " +
                                                  libusb_error_name(static_cast<int>(n)));
  Error last{ErrorCode::NotFound, describe() + ": not attached (no USB device " + hex4(id_.vendor) +
                                      ":" + hex4(id_.product) +
                                      (id_.serial.empty() ? "" : " serial " + id_.serial) + ")"};
  for (ssize_t i = 0; i < n && handle_ == nullptr; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(devs[i], &d) != 0) continue;
    if (d.idVendor != id_.vendor || d.idProduct != id_.product) continue;
    libusb_device_handle* h = nullptr;
    const int rc = libusb_open(devs[i], &h);
    const std::string where = "bus " + std::to_string(libusb_get_bus_number(devs[i])) + " port " +
                              std::to_string(libusb_get_port_number(devs[i]));
    if (rc != 0) {
      last =
          Error{codeFor(rc),
                describe() + " on " + where + ": cannot open: " + libusb_error_name(rc) +
                    (rc == LIBUSB_ERROR_ACCESS ? " (install the udev rule for this device)" : "")};
      continue;
    }
    if (!id_.serial.empty() && readSerial(h, d) != id_.serial) {
      libusb_close(h);
      continue;
    }
    // The HID driver owns the interface by default; take it for raw interrupt transfers.
    reattach_kernel_driver_ = libusb_kernel_driver_active(h, id_.interface_number) == 1;
    if (reattach_kernel_driver_) libusb_detach_kernel_driver(h, id_.interface_number);
    const int claim = libusb_claim_interface(h, id_.interface_number);
    if (claim != 0) {
      if (reattach_kernel_driver_) libusb_attach_kernel_driver(h, id_.interface_number);
      libusb_close(h);
      last = Error{codeFor(claim), describe() + " on " + where + ": cannot claim interface " +
                                       std::to_string(id_.interface_number) + ": " +
                                       libusb_error_name(claim)};
      continue;
    }
    handle_ = h;
    where_ = where;
  }
  libusb_free_device_list(devs, 1);
  if (handle_ == nullptr) return std::unexpected(last);
  return {};
}

void LibusbTransport::close() {
  if (handle_ == nullptr) return;
  libusb_release_interface(handle_, id_.interface_number);
  if (reattach_kernel_driver_) libusb_attach_kernel_driver(handle_, id_.interface_number);
  libusb_close(handle_);
  handle_ = nullptr;
  where_.clear();
}

Result<void> LibusbTransport::transfer(std::uint8_t endpoint, std::uint8_t* data,
                                       sched::Nanos timeout, const char* what) {
  if (handle_ == nullptr) return fail(ErrorCode::Disconnected, describe() + ": not open");
  int done = 0;
  const int rc = libusb_interrupt_transfer(handle_, endpoint, data, 64, &done, timeoutMs(timeout));
  if (rc == LIBUSB_ERROR_NO_DEVICE) {
    const std::string d = describe();
    close();
    return fail(ErrorCode::Disconnected, d + ": " + what + ": device unplugged");
  }
  if (rc != 0)
    return fail(codeFor(rc), describe() + ": " + what + " on endpoint " + std::to_string(endpoint) +
                                 ": " + libusb_error_name(rc));
  if (done != 64)
    return fail(ErrorCode::Protocol, describe() + ": " + what + " moved " + std::to_string(done) +
                                         " bytes, expected 64");
  return {};
}

Result<void> LibusbTransport::write(const UsbReport& report, sched::Nanos timeout) {
  UsbReport copy = report;  // libusb takes a non-const buffer
  return transfer(id_.endpoint_out, copy.data(), timeout, "interrupt OUT");
}

Result<void> LibusbTransport::read(UsbReport& report, sched::Nanos timeout) {
  return transfer(id_.endpoint_in, report.data(), timeout, "interrupt IN");
}

}  // namespace procam::drivers
