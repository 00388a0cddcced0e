#include "drivers/device_inventory.hpp"

#include <algorithm>
#include <filesystem>

#include "drivers/dlpc350.hpp"
#include "drivers/gpiod_chip.hpp"
#include "drivers/kms_scanout.hpp"
#include "drivers/libcamera_camera.hpp"
#include "drivers/libusb_transport.hpp"
#include "drivers/v4l2_camera.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam::drivers {
namespace {

void v4l2(std::vector<DeviceLine>& out) {
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind("video", 0) == 0) nodes.push_back(e.path().string());
  std::sort(nodes.begin(), nodes.end());
  if (nodes.empty()) out.push_back({"v4l2", "no /dev/video* nodes", false});
  for (const std::string& n : nodes) {
    auto cam = V4l2Camera::open(n);
    if (!cam) {
      out.push_back({"v4l2", cam.error().message, true});
      continue;
    }
    auto id = (*cam)->identity();
    std::string text = n + ": " + (id ? *id : id.error().message);
    auto modes = (*cam)->listModes();
    if (modes && !modes->empty()) {
      for (const auto& m : *modes)
        text +=
            "\n    " + std::string(pixelFormatName(m.format)) + " " + std::to_string(m.width) +
            "x" + std::to_string(m.height) +
            (m.max_fps > 0 ? " up to " + std::to_string(static_cast<int>(m.max_fps)) + " fps" : "");
    } else {
      text += " (no GREY, Y16 or YUYV capture formats)";
    }
    out.push_back({"v4l2", text, false});
  }
}

void libcamera(std::vector<DeviceLine>& out) {
  auto cams = listLibcameraCameras();
  if (!cams) {
    out.push_back({"libcamera", cams.error().message, true});
    return;
  }
  if (cams->empty()) out.push_back({"libcamera", "no cameras", false});
  for (const auto& c : *cams)
    out.push_back({"libcamera", c.id + (c.model.empty() ? "" : " (" + c.model + ")"), false});
}

void gpio(std::vector<DeviceLine>& out, bool lines) {
  const auto chips = listGpioChips();
  if (chips.empty()) out.push_back({"gpio", "no /dev/gpiochip* devices", false});
  for (const auto& c : chips) {
    if (!c.problem.empty()) {
      out.push_back({"gpio", c.problem, true});
      continue;
    }
    std::string text =
        c.path + ": " + c.name + " [" + c.label + "] " + std::to_string(c.lines) + " lines";
    if (lines)
      for (const auto& l : c.line_info)
        text += "\n    line " + std::to_string(l.offset) + " " +
                (l.name.empty() ? "unnamed" : l.name) +
                (l.used ? " used by " + (l.consumer.empty() ? std::string("kernel") : l.consumer)
                        : " free") +
                (l.output ? " output" : " input");
    out.push_back({"gpio", text, false});
  }
}

void dlp(std::vector<DeviceLine>& out, bool versions) {
  UsbDeviceId id{
      dlpc350::kVendorId, dlpc350::kProductId, {}, dlpc350::kEndpointOut, dlpc350::kEndpointIn, 0,
      "DLPC350"};
  auto t = LibusbTransport::create(id);
  if (!t) {
    out.push_back({"dlpc350", t.error().message, true});
    return;
  }
  auto found = (*t)->list();
  if (!found) {
    out.push_back({"dlpc350", found.error().message, true});
    return;
  }
  if (found->empty()) out.push_back({"dlpc350", "no DLPC350 (0451:6401) on USB", false});
  for (const auto& d : *found) {
    std::string text = "DLPC350 on bus " + std::to_string(d.bus) + " port " +
                       std::to_string(d.port) + (d.serial.empty() ? "" : " serial " + d.serial);
    if (!d.problem.empty()) {
      out.push_back({"dlpc350", text + ": " + d.problem, true});
      continue;
    }
    if (versions) {
      UsbDeviceId one = id;
      one.serial = d.serial;
      auto tr = LibusbTransport::create(one);
      if (tr) {
        sched::MonotonicClock clock;
        Dlpc350 ctl(std::move(*tr), clock);
        auto v = ctl.firmwareVersion();
        text += v ? ": " + *v : ": version unreadable: " + v.error().message;
        out.push_back({"dlpc350", text, !v.has_value()});
        continue;
      }
    }
    out.push_back({"dlpc350", text, false});
  }
}

void kmsOutputs(std::vector<DeviceLine>& out) {
  std::vector<std::string> problems;
  const auto conns = listKmsConnectors(&problems);
  for (const auto& p : problems) out.push_back({"kms", p, true});
  if (conns.empty() && problems.empty())
    out.push_back({"kms", "no /dev/dri/card* connectors", false});
  for (const auto& c : conns) {
    std::string text = c.card + " " + c.name + (c.connected ? " connected" : " disconnected");
    for (const auto& m : c.modes) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "\n    %ux%u@%.2f%s", m.width, m.height, m.refresh_hz,
                    m.preferred ? " (preferred)" : "");
      text += buf;
    }
    out.push_back({"kms", text, false});
  }
}

}  // namespace

std::vector<DeviceLine> listDevices(const InventoryOptions& options) {
  std::vector<DeviceLine> out;
  v4l2(out);
  libcamera(out);
  gpio(out, options.gpio_lines);
  dlp(out, options.query_dlp_versions);
  kmsOutputs(out);
  return out;
}

}  // namespace procam::drivers
