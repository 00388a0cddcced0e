#include "sched/realtime.hpp"

#include <fcntl.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace procam::sched {
namespace {

std::string errnoText(int err) {
  return std::strerror(err);
}

// Touch the stack the loop will use so its pages are resident before the first deadline.
__attribute__((noinline)) void prefaultStack(std::size_t bytes) {
  volatile unsigned char buf[64 * 1024];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
  if (bytes > sizeof buf) prefaultStack(bytes - sizeof buf);
}

}  // namespace

bool keepHeapResident() {
  // -1 is the largest threshold there is: never trim.
  return mallopt(M_TRIM_THRESHOLD, -1) == 1 && mallopt(M_MMAP_MAX, 0) == 1;
}

RealtimeSession::~RealtimeSession() {
  if (dma_fd_ >= 0) close(dma_fd_);
}

void RealtimeSession::apply(const RealtimeOptions& o) {
  if (o.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    notes_.push_back("mlockall: " + errnoText(errno));
  prefaultStack(o.prefault_stack_bytes);
  if (o.fifo) {
    sched_param sp{};
    sp.sched_priority = o.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0)
      notes_.push_back("SCHED_FIFO " + std::to_string(o.fifo_priority) + ": " + errnoText(rc));
    else
      fifo_active_ = true;
  }
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc != 0) notes_.push_back("pin to CPU " + std::to_string(o.cpu) + ": " + errnoText(rc));
  }
  if (o.dma_latency) {
    dma_fd_ = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    const std::int32_t zero = 0;
    if (dma_fd_ < 0 || write(dma_fd_, &zero, sizeof zero) != sizeof zero) {
      notes_.push_back("/dev/cpu_dma_latency: " + errnoText(errno));
      if (dma_fd_ >= 0) close(dma_fd_);
      dma_fd_ = -1;
    }
  }
}

std::string RealtimeSession::warningLine() const {
  if (notes_.empty()) return "";
  std::string line = "warning: real-time set-up incomplete (";
  for (std::size_t i = 0; i < notes_.size(); ++i) line += (i ? "; " : "") + notes_[i];
  return line + "); continuing without it";
}

}  // namespace procam::sched
