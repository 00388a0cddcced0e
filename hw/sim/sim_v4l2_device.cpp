#include "hw/sim/sim_v4l2_device.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace procam::hw::sim {
namespace {

class SimV4l2File final : public drivers::V4l2Device {
 public:
  explicit SimV4l2File(SimV4l2Device& dev) : dev_(dev) {}
  int ioctl(unsigned long request, void* arg) override { return dev_.ioctl(request, arg); }
  void* mmap(std::size_t length, off_t offset) override { return dev_.mmap(length, offset); }
  void munmap(void* address, std::size_t length) override { dev_.munmap(address, length); }
  int poll(sched::Nanos timeout) override { return dev_.poll(timeout); }
  std::string describe() const override { return dev_.describe(); }

 private:
  SimV4l2Device& dev_;
};

}  // namespace

std::unique_ptr<drivers::V4l2Device> SimV4l2Device::open() {
  return std::make_unique<SimV4l2File>(*this);
}

SimV4l2Device::SimV4l2Device(SimV4l2Config config) : cfg_(std::move(config)) {
  const SimV4l2Mode& m = cfg_.modes.front();
  fmt_.width = m.width;
  fmt_.height = m.height;
  fmt_.pixelformat = m.fourcc;
  fmt_.field = V4L2_FIELD_NONE;
  fmt_.bytesperline = bytesPerLine(m.fourcc, m.width);
  fmt_.sizeimage = fmt_.bytesperline * m.height;
  controls_[V4L2_CID_EXPOSURE_AUTO] = V4L2_EXPOSURE_APERTURE_PRIORITY;
  controls_[V4L2_CID_EXPOSURE_ABSOLUTE] = 100;
  controls_[V4L2_CID_GAIN] = 0;
  if (cfg_.trigger_control != 0) controls_[cfg_.trigger_control] = 0;
}

std::uint32_t SimV4l2Device::bytesPerLine(std::uint32_t fourcc, std::uint32_t w) const {
  return fourcc == V4L2_PIX_FMT_GREY ? w : 2 * w;
}

const SimV4l2Mode* SimV4l2Device::findMode(std::uint32_t fourcc, std::uint32_t w,
                                           std::uint32_t h) const {
  for (const auto& m : cfg_.modes)
    if (m.fourcc == fourcc && m.width == w && m.height == h) return &m;
  return nullptr;
}

int SimV4l2Device::setFormat(v4l2_format* f) {
  if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
  if (!bufs_.empty()) return EBUSY;
  v4l2_pix_format& p = f->fmt.pix;
  const SimV4l2Mode* m = findMode(p.pixelformat, p.width, p.height);
  if (m == nullptr) {
    // Like real drivers: adjust to something it can do rather than fail.
    m = &cfg_.modes.front();
    for (const auto& c : cfg_.modes)
      if (c.fourcc == p.pixelformat) {
        m = &c;
        break;
      }
  }
  p.width = m->width;
  p.height = m->height;
  p.pixelformat = m->fourcc;
  p.field = V4L2_FIELD_NONE;
  p.bytesperline = bytesPerLine(m->fourcc, m->width);
  p.sizeimage = p.bytesperline * m->height;
  fmt_ = p;
  return 0;
}

int SimV4l2Device::ioctl(unsigned long request, void* arg) {
  std::lock_guard lock(mu_);
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      std::strncpy(reinterpret_cast<char*>(c->driver), "procam-sim", sizeof c->driver - 1);
      std::strncpy(reinterpret_cast<char*>(c->card), "simulated camera", sizeof c->card - 1);
      c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      std::vector<std::uint32_t> fourccs;
      for (const auto& m : cfg_.modes)
        if (std::find(fourccs.begin(), fourccs.end(), m.fourcc) == fourccs.end())
          fourccs.push_back(m.fourcc);
      if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= fourccs.size()) return EINVAL;
      d->pixelformat = fourccs[d->index];
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* s = static_cast<v4l2_frmsizeenum*>(arg);
      std::uint32_t i = 0;
      for (const auto& m : cfg_.modes) {
        if (m.fourcc != s->pixel_format) continue;
        if (i++ == s->index) {
          s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
          s->discrete = {m.width, m.height};
          return 0;
        }
      }
      return EINVAL;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* iv = static_cast<v4l2_frmivalenum*>(arg);
      const SimV4l2Mode* m = findMode(iv->pixel_format, iv->width, iv->height);
      if (m == nullptr || iv->index != 0) return EINVAL;
      iv->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      iv->discrete = {1000, static_cast<std::uint32_t>(m->max_fps * 1000)};
      return 0;
    }
    case VIDIOC_G_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      f->fmt.pix = fmt_;
      return 0;
    }
    case VIDIOC_S_FMT:
      return setFormat(static_cast<v4l2_format*>(arg));
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      auto it = controls_.find(c->id);
      if (it == controls_.end()) return EINVAL;
      if (request == VIDIOC_G_CTRL)
        c->value = it->second;
      else
        it->second = c->value;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
      if (request == VIDIOC_S_PARM && p->parm.capture.timeperframe.denominator != 0)
        timeperframe_ = p->parm.capture.timeperframe;
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = timeperframe_;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) return EINVAL;
      if (streaming_ || mappings_ > 0) return EBUSY;
      bufs_.clear();
      queued_.clear();
      done_.clear();
      const std::uint32_t n = std::min(r->count, cfg_.max_buffers);
      for (std::uint32_t i = 0; i < n; ++i) {
        Buf b;
        b.mem.assign(fmt_.sizeimage, 0);
        b.offset = i * ((fmt_.sizeimage + 4095u) & ~4095u);
        bufs_.push_back(std::move(b));
      }
      r->count = n;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= bufs_.size()) return EINVAL;
      b->length = static_cast<std::uint32_t>(bufs_[b->index].mem.size());
      b->m.offset = bufs_[b->index].offset;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= bufs_.size() || b->memory != V4L2_MEMORY_MMAP) return EINVAL;
      Buf& buf = bufs_[b->index];
      if (buf.state != Buf::Idle) return EINVAL;  // already the driver's
      buf.state = Buf::Queued;
      queued_.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!streaming_) return EINVAL;
      if (done_.empty()) return EAGAIN;
      const std::uint32_t i = done_.front();
      done_.pop_front();
      bufs_[i].state = Buf::Idle;
      *b = bufs_[i].info;
      return 0;
    }
    case VIDIOC_STREAMON:
      if (bufs_.empty()) return EINVAL;
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      for (auto& b : bufs_) b.state = Buf::Idle;
      queued_.clear();
      done_.clear();
      return 0;
    default:
      return ENOTTY;
  }
}

void* SimV4l2Device::mmap(std::size_t length, off_t offset) {
  std::lock_guard lock(mu_);
  for (auto& b : bufs_)
    if (b.offset == static_cast<std::uint32_t>(offset) && length <= b.mem.size()) {
      ++mappings_;
      return b.mem.data();
    }
  return nullptr;
}

void SimV4l2Device::munmap(void*, std::size_t) {
  std::lock_guard lock(mu_);
  if (mappings_ > 0) --mappings_;
}

int SimV4l2Device::poll(sched::Nanos) {
  std::lock_guard lock(mu_);
  // Frames are emitted by the test before it polls, so waiting could never help.
  return done_.empty() ? 0 : 1;
}

bool SimV4l2Device::emitFrame(const SimFrame& frame) {
  std::lock_guard lock(mu_);
  const std::uint32_t seq = sequence_++;
  if (!streaming_ || queued_.empty()) return false;
  const std::uint32_t i = queued_.front();
  queued_.pop_front();
  Buf& b = bufs_[i];
  std::span<std::uint8_t> image(b.mem.data(), fmt_.sizeimage);
  if (frame.fill) {
    frame.fill(image, seq);
  } else {
    for (std::size_t k = 0; k < image.size(); ++k) image[k] = static_cast<std::uint8_t>(seq + k);
  }
  b.info = {};
  b.info.index = i;
  b.info.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.info.memory = V4L2_MEMORY_MMAP;
  b.info.bytesused = fmt_.sizeimage;
  b.info.sequence = seq;
  b.info.field = V4L2_FIELD_NONE;
  b.info.flags = frame.timestamp_flags | (frame.error ? V4L2_BUF_FLAG_ERROR : 0);
  b.info.timestamp.tv_sec = frame.timestamp_ns / 1'000'000'000;
  b.info.timestamp.tv_usec = (frame.timestamp_ns % 1'000'000'000) / 1'000;
  b.info.length = static_cast<std::uint32_t>(b.mem.size());
  b.info.m.offset = b.offset;
  b.state = Buf::Done;
  done_.push_back(i);
  return true;
}

void SimV4l2Device::loseFrames(std::uint32_t count) {
  std::lock_guard lock(mu_);
  sequence_ += count;
}

std::int32_t SimV4l2Device::control(std::uint32_t id) const {
  std::lock_guard lock(mu_);
  auto it = controls_.find(id);
  return it == controls_.end() ? -1 : it->second;
}
bool SimV4l2Device::streaming() const {
  std::lock_guard lock(mu_);
  return streaming_;
}
std::size_t SimV4l2Device::queued() const {
  std::lock_guard lock(mu_);
  return queued_.size();
}
int SimV4l2Device::mappings() const {
  std::lock_guard lock(mu_);
  return mappings_;
}
const std::uint8_t* SimV4l2Device::bufferMemory(std::uint32_t index) const {
  std::lock_guard lock(mu_);
  return index < bufs_.size() ? bufs_[index].mem.data() : nullptr;
}

}  // namespace procam::hw::sim
