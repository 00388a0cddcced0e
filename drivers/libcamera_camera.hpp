#pragma once
// Camera on libcamera 0.0.3 (Debian 12). libcamera completes requests on its own thread: the
// completion handler only queues the finished request and bumps an eventfd; dequeue() waits on
// that eventfd (poll with the timeout) and does everything else on the caller's thread. libcamera
// types stay behind the pointer to the implementation. One CameraManager serves the process, as
// libcamera requires; every LibcameraCamera shares it.
//
// Formats: GREY as R8, YUYV; libcamera 0.0.3 has no 16-bit greyscale format, so Y16 is refused.
// Timestamps: the SensorTimestamp metadata (start of exposure of the first row, in ns; pipelines
// take it from CLOCK_MONOTONIC V4L2 stamps), else the buffer's own timestamp marked Unknown.
#include <memory>
#include <string>
#include <vector>

#include "drivers/camera.hpp"

namespace procam::drivers {

struct LibcameraInfo {
  std::string id;
  std::string model;
};

// Cameras libcamera sees (for `procam devices`).
Result<std::vector<LibcameraInfo>> listLibcameraCameras();

class LibcameraCamera final : public Camera {
 public:
  // `id` empty: the first camera.
  static Result<std::unique_ptr<LibcameraCamera>> open(const std::string& id);
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;

  std::string describe() const override;
  Result<std::vector<CameraMode>> listModes() override;
  Result<void> configure(const CameraConfig& config) override;
  Result<void> start() override;
  Result<void> stop() override;
  Result<std::optional<CapturedFrame>> dequeue(sched::Nanos timeout) override;
  Result<void> release(const CapturedFrame& frame) override;
  std::uint64_t drops() const override;

  struct Impl;

 private:
  explicit LibcameraCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::drivers
