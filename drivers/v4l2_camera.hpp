#pragma once
// Camera on V4L2 streaming I/O with MMAP buffers (REQBUFS, QUERYBUF + mmap, QBUF all, STREAMON,
// poll, DQBUF, QBUF again), for GREY, Y16 and YUYV. Timestamp flags are honoured: only
// V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC frames are on the unit clock, and the source flag says
// whether the stamp is the start of exposure or the end of the frame. A sequence gap counts as
// dropped frames. V4L2 has no standard external-trigger control: the sensor's vendor control is
// named in the options.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera.hpp"
#include "drivers/v4l2_device.hpp"

namespace procam::drivers {

struct V4l2Options {
  std::uint32_t trigger_control = 0;  // control id switching external trigger on (0: none)
  std::int32_t trigger_on = 1;
  std::int32_t trigger_off = 0;
};

// V4L2 fourcc of a procam pixel format.
std::uint32_t v4l2FourCc(PixelFormat f);
std::optional<PixelFormat> fromV4l2FourCc(std::uint32_t fourcc);

class V4l2Camera final : public Camera {
 public:
  static Result<std::unique_ptr<V4l2Camera>> open(const std::string& path, V4l2Options opt = {});
  explicit V4l2Camera(std::unique_ptr<V4l2Device> device, V4l2Options opt = {});
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  std::string describe() const override;
  Result<std::vector<CameraMode>> listModes() override;
  Result<void> configure(const CameraConfig& config) override;
  Result<void> start() override;
  Result<void> stop() override;
  Result<std::optional<CapturedFrame>> dequeue(sched::Nanos timeout) override;
  Result<void> release(const CapturedFrame& frame) override;
  std::uint64_t drops() const override { return drops_; }

  // Driver and card names from QUERYCAP ("uvcvideo: USB Camera").
  Result<std::string> identity();

 private:
  struct Buffer {
    void* address = nullptr;
    std::size_t length = 0;
  };
  Result<void> setControl(std::uint32_t id, std::int32_t value, const char* what);
  Result<void> freeBuffers();
  std::string where(const char* call) const;

  std::unique_ptr<V4l2Device> dev_;
  V4l2Options opt_;
  CameraConfig cfg_;
  bool configured_ = false;
  bool streaming_ = false;
  std::uint32_t stride_ = 0;
  std::vector<Buffer> buffers_;
  std::optional<std::uint32_t> last_sequence_;
  std::uint64_t drops_ = 0;
};

}  // namespace procam::drivers
