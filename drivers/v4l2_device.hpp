#pragma once
// The seam under the V4L2 camera: the kernel calls it makes on a video node (ioctl, mmap, munmap,
// poll). KernelV4l2Device passes them to a real /dev/video*; hw/sim's SimV4l2Device implements the
// same ioctls on in-memory buffers, so V4l2Camera's buffer, timestamp and sequence handling runs
// unchanged in tests.
#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <string>

#include "drivers/error.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

class V4l2Device {
 public:
  virtual ~V4l2Device() = default;
  // 0 on success, else the errno value (EINTR already retried).
  virtual int ioctl(unsigned long request, void* arg) = 0;
  // nullptr on failure.
  virtual void* mmap(std::size_t length, off_t offset) = 0;
  virtual void munmap(void* address, std::size_t length) = 0;
  // 1: a buffer is ready, 0: timeout, negative: -errno.
  virtual int poll(sched::Nanos timeout) = 0;
  virtual std::string describe() const = 0;
};

// A /dev/video* node, opened non-blocking; closed with the object.
class KernelV4l2Device final : public V4l2Device {
 public:
  static Result<std::unique_ptr<KernelV4l2Device>> open(const std::string& path);
  ~KernelV4l2Device() override;
  KernelV4l2Device(const KernelV4l2Device&) = delete;
  KernelV4l2Device& operator=(const KernelV4l2Device&) = delete;

  int ioctl(unsigned long request, void* arg) override;
  void* mmap(std::size_t length, off_t offset) override;
  void munmap(void* address, std::size_t length) override;
  int poll(sched::Nanos timeout) override;
  std::string describe() const override { return path_; }

 private:
  KernelV4l2Device(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_;
  std::string path_;
};

}  // namespace procam::drivers
