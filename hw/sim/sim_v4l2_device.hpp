#pragma once
// A simulated V4L2 capture node at ioctl level, behind drivers::V4l2Device: QUERYCAP, ENUM_FMT,
// ENUM_FRAMESIZES, ENUM_FRAMEINTERVALS, G/S_FMT (adjusting what it cannot do, as drivers do),
// G/S_CTRL, G/S_PARM, REQBUFS/QUERYBUF/mmap (MMAP only, in-memory buffers), QBUF, DQBUF,
// STREAMON/OFF and poll. Frames come from the test or the simulated office through emitFrame():
// the sensor's sequence counter advances for every frame, so a frame that finds no queued buffer
// is lost and shows up as a sequence gap, exactly as on a real device.
#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "drivers/v4l2_device.hpp"

namespace procam::hw::sim {

struct SimV4l2Mode {
  std::uint32_t fourcc = V4L2_PIX_FMT_GREY;
  std::uint32_t width = 640, height = 480;
  double max_fps = 60;
};

struct SimV4l2Config {
  std::string name = "/dev/video-sim0";
  std::vector<SimV4l2Mode> modes{{V4L2_PIX_FMT_GREY, 640, 480, 120},
                                 {V4L2_PIX_FMT_Y16, 640, 480, 60},
                                 {V4L2_PIX_FMT_YUYV, 640, 480, 30},
                                 {V4L2_PIX_FMT_GREY, 1280, 1024, 60}};
  std::uint32_t max_buffers = 8;
  std::uint32_t trigger_control = 0;  // a vendor control id to accept (0: none)
};

struct SimFrame {
  std::int64_t timestamp_ns = 0;
  std::uint32_t timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  bool error = false;
  // Fills the image; default: byte i = (sequence + i) mod 256.
  std::function<void(std::span<std::uint8_t> image, std::uint32_t sequence)> fill;
};

class SimV4l2Device final : public drivers::V4l2Device {
 public:
  explicit SimV4l2Device(SimV4l2Config config = {});

  int ioctl(unsigned long request, void* arg) override;
  void* mmap(std::size_t length, off_t offset) override;
  void munmap(void* address, std::size_t length) override;
  int poll(sched::Nanos timeout) override;
  std::string describe() const override { return cfg_.name; }

  // An open file on this node for the camera driver to own (the device outlives it).
  std::unique_ptr<drivers::V4l2Device> open();

  // The sensor produced a frame. Returns false when it was lost (streaming off or no buffer).
  bool emitFrame(const SimFrame& frame);
  // Frames lost before they reached the driver (sequence advances, nothing delivered).
  void loseFrames(std::uint32_t count);

  std::int32_t control(std::uint32_t id) const;
  bool streaming() const;
  std::size_t queued() const;
  int mappings() const;
  const std::uint8_t* bufferMemory(std::uint32_t index) const;

 private:
  struct Buf {
    std::vector<std::uint8_t> mem;
    std::uint32_t offset = 0;
    enum State { Idle, Queued, Done } state = Idle;
    v4l2_buffer info{};
  };
  int setFormat(v4l2_format* f);
  const SimV4l2Mode* findMode(std::uint32_t fourcc, std::uint32_t w, std::uint32_t h) const;
  std::uint32_t bytesPerLine(std::uint32_t fourcc, std::uint32_t w) const;

  SimV4l2Config cfg_;
  mutable std::mutex mu_;
  v4l2_pix_format fmt_{};
  v4l2_fract timeperframe_{1, 60};
  std::map<std::uint32_t, std::int32_t> controls_;
  std::vector<Buf> bufs_;
  std::deque<std::uint32_t> queued_, done_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  int mappings_ = 0;
};

}  // namespace procam::hw::sim
