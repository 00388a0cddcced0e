#include "drivers/v4l2_device.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

namespace procam::drivers {

Result<std::unique_ptr<KernelV4l2Device>> KernelV4l2Device::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    std::string msg = path + ": cannot open: " + errnoText(err);
    if (err == EACCES) msg += " (add the user to the video group)";
    return fail(codeForErrno(err), msg, static_cast<std::uint32_t>(err));
  }
  return std::unique_ptr<KernelV4l2Device>(new KernelV4l2Device(fd, path));
}

KernelV4l2Device::~KernelV4l2Device() {
  ::close(fd_);
}

int KernelV4l2Device::ioctl(unsigned long request, void* arg) {
  int rc;
  do {
    rc = ::ioctl(fd_, request, arg);
  } while (rc < 0 && errno == EINTR);
  return rc < 0 ? errno : 0;
}

void* KernelV4l2Device::mmap(std::size_t length, off_t offset) {
  void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, offset);
  return p == MAP_FAILED ? nullptr : p;
}

void KernelV4l2Device::munmap(void* address, std::size_t length) {
  ::munmap(address, length);
}

int KernelV4l2Device::poll(sched::Nanos timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
  int rc;
  do {
    rc = ::poll(&p, 1, ms);
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) return -errno;
  if (rc > 0 && (p.revents & POLLERR)) return -EIO;
  return rc > 0 ? 1 : 0;
}

}  // namespace procam::drivers
