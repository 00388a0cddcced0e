#include "drivers/v4l2_camera.hpp"

#include <linux/videodev2.h>

#include <cmath>
#include <cstring>

namespace procam::drivers {
namespace {

std::string fourccText(std::uint32_t f) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i)
    s[static_cast<std::size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xFF);
  return s;
}

}  // namespace

std::uint32_t v4l2FourCc(PixelFormat f) {
  switch (f) {
    case PixelFormat::Grey:
      return V4L2_PIX_FMT_GREY;
    case PixelFormat::Y16:
      return V4L2_PIX_FMT_Y16;
    case PixelFormat::Yuyv:
      return V4L2_PIX_FMT_YUYV;
  }
  return 0;
}

std::optional<PixelFormat> fromV4l2FourCc(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
      return PixelFormat::Grey;
    case V4L2_PIX_FMT_Y16:
      return PixelFormat::Y16;
    case V4L2_PIX_FMT_YUYV:
      return PixelFormat::Yuyv;
    default:
      return std::nullopt;
  }
}

Result<std::unique_ptr<V4l2Camera>> V4l2Camera::open(const std::string& path, V4l2Options opt) {
  auto dev = KernelV4l2Device::open(path);
  if (!dev) return std::unexpected(dev.error());
  return std::make_unique<V4l2Camera>(std::move(*dev), opt);
}

V4l2Camera::V4l2Camera(std::unique_ptr<V4l2Device> device, V4l2Options opt)
    : dev_(std::move(device)), opt_(opt) {}

V4l2Camera::~V4l2Camera() {
  if (streaming_) (void)stop();
  (void)freeBuffers();
}

std::string V4l2Camera::describe() const {
  return dev_->describe();
}

std::string V4l2Camera::where(const char* call) const {
  return dev_->describe() + ": " + call;
}

Result<std::string> V4l2Camera::identity() {
  v4l2_capability cap{};
  if (int e = dev_->ioctl(VIDIOC_QUERYCAP, &cap); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_QUERYCAP") + ": " + errnoText(e),
                static_cast<std::uint32_t>(e));
  return std::string(reinterpret_cast<const char*>(cap.driver)) + ": " +
         reinterpret_cast<const char*>(cap.card);
}

Result<std::vector<CameraMode>> V4l2Camera::listModes() {
  std::vector<CameraMode> modes;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc fd{};
    fd.index = i;
    fd.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (dev_->ioctl(VIDIOC_ENUM_FMT, &fd) != 0) break;  // EINVAL ends the list
    const auto pf = fromV4l2FourCc(fd.pixelformat);
    if (!pf) continue;  // a format procam does not use
    for (std::uint32_t j = 0;; ++j) {
      v4l2_frmsizeenum fs{};
      fs.index = j;
      fs.pixel_format = fd.pixelformat;
      if (dev_->ioctl(VIDIOC_ENUM_FRAMESIZES, &fs) != 0) break;
      CameraMode m;
      m.format = *pf;
      if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        m.width = fs.discrete.width;
        m.height = fs.discrete.height;
      } else {
        m.width = fs.stepwise.max_width;
        m.height = fs.stepwise.max_height;
      }
      v4l2_frmivalenum fi{};
      fi.index = 0;
      fi.pixel_format = fd.pixelformat;
      fi.width = m.width;
      fi.height = m.height;
      if (dev_->ioctl(VIDIOC_ENUM_FRAMEINTERVALS, &fi) == 0) {
        const v4l2_fract& f = fi.type == V4L2_FRMIVAL_TYPE_DISCRETE ? fi.discrete : fi.stepwise.min;
        if (f.numerator != 0) m.max_fps = static_cast<double>(f.denominator) / f.numerator;
      }
      modes.push_back(m);
      if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;
    }
  }
  return modes;
}

Result<void> V4l2Camera::setControl(std::uint32_t id, std::int32_t value, const char* what) {
  v4l2_control c{id, value};
  if (int e = dev_->ioctl(VIDIOC_S_CTRL, &c); e != 0) {
    const ErrorCode code = e == EINVAL ? ErrorCode::Unsupported : codeForErrno(e);
    return fail(code,
                where("VIDIOC_S_CTRL") + " " + what + " = " + std::to_string(value) + ": " +
                    errnoText(e) + (e == EINVAL ? " (no such control, or out of range)" : ""),
                static_cast<std::uint32_t>(e));
  }
  return {};
}

Result<void> V4l2Camera::freeBuffers() {
  for (Buffer& b : buffers_)
    if (b.address != nullptr) dev_->munmap(b.address, b.length);
  const bool had = !buffers_.empty();
  buffers_.clear();
  if (!had) return {};
  v4l2_requestbuffers rb{};
  rb.count = 0;
  rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  rb.memory = V4L2_MEMORY_MMAP;
  if (int e = dev_->ioctl(VIDIOC_REQBUFS, &rb); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_REQBUFS 0") + ": " + errnoText(e));
  return {};
}

Result<void> V4l2Camera::configure(const CameraConfig& c) {
  if (streaming_) return fail(ErrorCode::Busy, where("configure") + ": stop streaming first");
  configured_ = false;
  if (auto f = freeBuffers(); !f) return f;
  v4l2_capability cap{};
  if (int e = dev_->ioctl(VIDIOC_QUERYCAP, &cap); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_QUERYCAP") + ": " + errnoText(e));
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
    return fail(ErrorCode::Unsupported, where("VIDIOC_QUERYCAP") +
                                            ": not a streaming capture device (capabilities " +
                                            std::to_string(caps) + ")");

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = c.width;
  fmt.fmt.pix.height = c.height;
  fmt.fmt.pix.pixelformat = v4l2FourCc(c.format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (int e = dev_->ioctl(VIDIOC_S_FMT, &fmt); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_S_FMT") + ": " + errnoText(e));
  // Drivers adjust what they cannot do instead of failing: compare.
  if (fmt.fmt.pix.width != c.width || fmt.fmt.pix.height != c.height ||
      fmt.fmt.pix.pixelformat != v4l2FourCc(c.format))
    return fail(ErrorCode::InvalidArgument,
                where("VIDIOC_S_FMT") + ": asked for " + std::to_string(c.width) + "x" +
                    std::to_string(c.height) + " " + std::string(pixelFormatName(c.format)) +
                    ", the device offers " + std::to_string(fmt.fmt.pix.width) + "x" +
                    std::to_string(fmt.fmt.pix.height) + " " + fourccText(fmt.fmt.pix.pixelformat));
  stride_ = fmt.fmt.pix.bytesperline != 0
                ? fmt.fmt.pix.bytesperline
                : c.width * static_cast<std::uint32_t>(bytesPerPixel(c.format));

  if (c.exposure.count() > 0) {
    if (auto r = setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "exposure_auto"); !r)
      return r;
    // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us units.
    const auto units = static_cast<std::int32_t>(
        std::max<std::int64_t>(1, (c.exposure.count() + 50'000) / 100'000));
    if (auto r = setControl(V4L2_CID_EXPOSURE_ABSOLUTE, units, "exposure_absolute (100 us)"); !r)
      return r;
  }
  if (c.gain >= 0) {
    if (auto r = setControl(V4L2_CID_GAIN, static_cast<std::int32_t>(std::lround(c.gain)), "gain");
        !r)
      return r;
  }
  if (c.external_trigger) {
    if (opt_.trigger_control == 0)
      return fail(ErrorCode::Unsupported,
                  where("configure") +
                      ": external trigger asked, but V4L2 has no standard trigger control: set "
                      "V4l2Options::trigger_control to the sensor's vendor control id");
    if (auto r = setControl(opt_.trigger_control, opt_.trigger_on, "external trigger"); !r)
      return r;
  } else {
    if (opt_.trigger_control != 0)
      if (auto r = setControl(opt_.trigger_control, opt_.trigger_off, "external trigger"); !r)
        return r;
    if (c.frame_rate_hz > 0) {
      v4l2_streamparm parm{};
      parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      parm.parm.capture.timeperframe.numerator = 1000;
      parm.parm.capture.timeperframe.denominator =
          static_cast<std::uint32_t>(std::lround(c.frame_rate_hz * 1000));
      if (int e = dev_->ioctl(VIDIOC_S_PARM, &parm); e != 0)
        return fail(codeForErrno(e), where("VIDIOC_S_PARM") + " " +
                                         std::to_string(c.frame_rate_hz) + " Hz: " + errnoText(e));
    }
  }

  v4l2_requestbuffers rb{};
  rb.count = static_cast<std::uint32_t>(std::max(2, c.buffers));
  rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  rb.memory = V4L2_MEMORY_MMAP;
  if (int e = dev_->ioctl(VIDIOC_REQBUFS, &rb); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_REQBUFS") + " " + std::to_string(c.buffers) +
                                     " MMAP buffers: " + errnoText(e));
  if (rb.count < 2)
    return fail(ErrorCode::Io, where("VIDIOC_REQBUFS") + ": got " + std::to_string(rb.count) +
                                   " buffers, expected at least 2");
  for (std::uint32_t i = 0; i < rb.count; ++i) {
    v4l2_buffer b{};
    b.index = i;
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (int e = dev_->ioctl(VIDIOC_QUERYBUF, &b); e != 0)
      return fail(codeForErrno(e),
                  where("VIDIOC_QUERYBUF") + " " + std::to_string(i) + ": " + errnoText(e));
    void* p = dev_->mmap(b.length, static_cast<off_t>(b.m.offset));
    if (p == nullptr)
      return fail(ErrorCode::Io, where("mmap") + " buffer " + std::to_string(i) + " (" +
                                     std::to_string(b.length) + " bytes) failed");
    buffers_.push_back(Buffer{p, b.length});
  }
  cfg_ = c;
  configured_ = true;
  return {};
}

Result<void> V4l2Camera::start() {
  if (!configured_) return fail(ErrorCode::InvalidArgument, where("start") + ": configure first");
  if (streaming_) return {};
  for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b{};
    b.index = i;
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (int e = dev_->ioctl(VIDIOC_QBUF, &b); e != 0)
      return fail(codeForErrno(e),
                  where("VIDIOC_QBUF") + " " + std::to_string(i) + ": " + errnoText(e));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (int e = dev_->ioctl(VIDIOC_STREAMON, &type); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_STREAMON") + ": " + errnoText(e));
  streaming_ = true;
  last_sequence_.reset();
  return {};
}

Result<void> V4l2Camera::stop() {
  if (!streaming_) return {};
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  streaming_ = false;  // STREAMOFF returns every buffer to us, whatever it answers
  if (int e = dev_->ioctl(VIDIOC_STREAMOFF, &type); e != 0)
    return fail(codeForErrno(e), where("VIDIOC_STREAMOFF") + ": " + errnoText(e));
  return {};
}

Result<std::optional<CapturedFrame>> V4l2Camera::dequeue(sched::Nanos timeout) {
  if (!streaming_) return fail(ErrorCode::InvalidArgument, where("dequeue") + ": not streaming");
  const int ready = dev_->poll(timeout);
  if (ready < 0) return fail(codeForErrno(-ready), where("poll") + ": " + errnoText(-ready));
  if (ready == 0) return std::optional<CapturedFrame>{};
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (int e = dev_->ioctl(VIDIOC_DQBUF, &b); e != 0) {
    if (e == EAGAIN) return std::optional<CapturedFrame>{};
    if (e == ENODEV) return fail(ErrorCode::Disconnected, where("VIDIOC_DQBUF") + ": device gone");
    return fail(codeForErrno(e), where("VIDIOC_DQBUF") + ": " + errnoText(e));
  }
  if (b.index >= buffers_.size())
    return fail(ErrorCode::Protocol, where("VIDIOC_DQBUF") + ": buffer index " +
                                         std::to_string(b.index) + ", expected < " +
                                         std::to_string(buffers_.size()));
  CapturedFrame f;
  f.buffer = static_cast<int>(b.index);
  f.width = cfg_.width;
  f.height = cfg_.height;
  f.stride = stride_;
  f.format = cfg_.format;
  const std::size_t used = std::min<std::size_t>(b.bytesused, buffers_[b.index].length);
  f.data = {static_cast<const std::uint8_t*>(buffers_[b.index].address), used};
  f.timestamp = sched::atNanos(static_cast<std::int64_t>(b.timestamp.tv_sec) * 1'000'000'000 +
                               static_cast<std::int64_t>(b.timestamp.tv_usec) * 1'000);
  f.monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  switch (b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) {
    case V4L2_BUF_FLAG_TSTAMP_SRC_SOE:
      f.source = TimestampSource::StartOfExposure;
      break;
    case V4L2_BUF_FLAG_TSTAMP_SRC_EOF:
      f.source = TimestampSource::EndOfFrame;
      break;
    default:
      f.source = TimestampSource::Unknown;
      break;
  }
  f.sequence = b.sequence;
  f.corrupt = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
  if (last_sequence_ && b.sequence > *last_sequence_ + 1)
    f.dropped_before = b.sequence - *last_sequence_ - 1;
  last_sequence_ = b.sequence;
  drops_ += f.dropped_before + (f.corrupt ? 1 : 0);
  return std::optional<CapturedFrame>{f};
}

Result<void> V4l2Camera::release(const CapturedFrame& frame) {
  if (!streaming_) return {};  // STREAMOFF already took every buffer back
  if (frame.buffer < 0 || static_cast<std::size_t>(frame.buffer) >= buffers_.size())
    return fail(
        ErrorCode::InvalidArgument,
        where("release") + ": buffer " + std::to_string(frame.buffer) + " is not one of ours");
  v4l2_buffer b{};
  b.index = static_cast<std::uint32_t>(frame.buffer);
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (int e = dev_->ioctl(VIDIOC_QBUF, &b); e != 0)
    return fail(codeForErrno(e),
                where("VIDIOC_QBUF") + " " + std::to_string(frame.buffer) + ": " + errnoText(e));
  return {};
}

}  // namespace procam::drivers
