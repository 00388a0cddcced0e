#pragma once
// A camera as the unit uses it: list modes, configure (size, pixel format, exposure, gain, frame
// rate or external trigger), start, stop, dequeue frames with their monotonic timestamps (and
// whether the stamp marks the start of exposure or the end of the frame), sequence numbers and
// drop counts. Frames stay in the backend's buffers (no copy) until release(). Backends: V4L2
// (v4l2_camera.hpp) and libcamera (libcamera_camera.hpp); hw/sim has frame-level simulated ones.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/error.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

enum class PixelFormat : std::uint8_t { Grey, Y16, Yuyv };
std::string_view pixelFormatName(PixelFormat f);
// Bytes per pixel of the (packed) formats above.
int bytesPerPixel(PixelFormat f);

enum class TimestampSource : std::uint8_t {
  StartOfExposure,
  EndOfFrame,  // lags the exposure by exposure + readout
  Unknown,
};

struct CameraMode {
  std::uint32_t width = 0, height = 0;
  PixelFormat format = PixelFormat::Grey;
  double max_fps = 0;  // 0: not reported
};

struct CameraConfig {
  std::uint32_t width = 640, height = 480;
  PixelFormat format = PixelFormat::Grey;
  sched::Nanos exposure{0};  // 0: leave as it is
  double gain = -1;          // < 0: leave as it is
  double frame_rate_hz = 0;  // 0: leave; ignored with external_trigger
  bool external_trigger = false;
  int buffers = 4;
};

struct CapturedFrame {
  std::span<const std::uint8_t> data;  // valid until release()
  std::uint32_t width = 0, height = 0, stride = 0;
  PixelFormat format = PixelFormat::Grey;
  sched::TimePoint timestamp{};
  TimestampSource source = TimestampSource::Unknown;
  bool monotonic =
      false;  // stamped on CLOCK_MONOTONIC (the unit clock); else unusable for matching
  std::uint32_t sequence = 0;
  std::uint32_t dropped_before = 0;  // frames lost between the previous one and this (sequence gap)
  bool corrupt = false;              // the driver flagged the buffer (V4L2_BUF_FLAG_ERROR)
  int buffer = -1;                   // backend's buffer index, for release()
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual std::string describe() const = 0;
  virtual Result<std::vector<CameraMode>> listModes() = 0;
  virtual Result<void> configure(const CameraConfig& config) = 0;
  virtual Result<void> start() = 0;
  virtual Result<void> stop() = 0;
  // Waits up to `timeout` for the next frame: nullopt when none came.
  virtual Result<std::optional<CapturedFrame>> dequeue(sched::Nanos timeout) = 0;
  // Gives the frame's buffer back to the device.
  virtual Result<void> release(const CapturedFrame& frame) = 0;
  // Frames lost so far (sequence gaps, buffers the device marked bad).
  virtual std::uint64_t drops() const = 0;
};

}  // namespace procam::drivers
