#pragma once
// What is attached, for `procam devices`: V4L2 nodes with their procam formats, libcamera
// cameras, GPIO chips and their lines, DLP controllers on USB with firmware versions, KMS
// connectors. A device that exists but cannot be opened gets a line saying why (permissions, udev
// rule), never silence.
#include <string>
#include <vector>

namespace procam::drivers {

struct DeviceLine {
  std::string kind;  // "v4l2", "libcamera", "gpio", "dlpc350", "kms"
  std::string text;
  bool problem = false;
};

struct InventoryOptions {
  bool query_dlp_versions = true;  // opens each controller to read its firmware version
  bool gpio_lines = true;          // one line per GPIO line (name, consumer, direction)
};

std::vector<DeviceLine> listDevices(const InventoryOptions& options = {});

}  // namespace procam::drivers
