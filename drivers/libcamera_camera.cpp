#include "drivers/libcamera_camera.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <libcamera/libcamera.h>
#include <cerrno>
#include <deque>
#include <map>
#include <mutex>

namespace procam::drivers {
namespace {

namespace lc = libcamera;

// libcamera allows one CameraManager per process: shared by every camera, started once.
Result<std::shared_ptr<lc::CameraManager>> manager() {
  static std::mutex mu;
  static std::weak_ptr<lc::CameraManager> weak;
  std::lock_guard lock(mu);
  if (auto m = weak.lock()) return m;
  auto m = std::shared_ptr<lc::CameraManager>(new lc::CameraManager, [](lc::CameraManager* p) {
    p->stop();
    delete p;
  });
  if (int rc = m->start(); rc != 0)
    return fail(codeForErrno(-rc), "libcamera: CameraManager::start failed: " + errnoText(-rc));
  weak = m;
  return m;
}

std::optional<lc::PixelFormat> toLibcamera(PixelFormat f) {
  switch (f) {
    case PixelFormat::Grey:
      return lc::formats::R8;
    case PixelFormat::Yuyv:
      return lc::formats::YUYV;
    case PixelFormat::Y16:
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<PixelFormat> fromLibcamera(const lc::PixelFormat& f) {
  if (f == lc::formats::R8) return PixelFormat::Grey;
  if (f == lc::formats::YUYV) return PixelFormat::Yuyv;
  return std::nullopt;
}

struct Mapping {
  void* base = nullptr;
  std::size_t length = 0;
  const std::uint8_t* data = nullptr;
};

}  // namespace

struct LibcameraCamera::Impl {
  std::shared_ptr<lc::CameraManager> mgr;
  std::shared_ptr<lc::Camera> cam;
  std::unique_ptr<lc::CameraConfiguration> config;
  std::unique_ptr<lc::FrameBufferAllocator> alloc;
  std::vector<std::unique_ptr<lc::Request>> requests;
  std::map<const lc::FrameBuffer*, Mapping> maps;
  lc::Stream* stream = nullptr;
  CameraConfig cfg;
  bool acquired = false, running = false;
  int event_fd = -1;
  std::mutex mu;                  // guards done (shared with libcamera's thread)
  std::deque<lc::Request*> done;  // completed, not yet dequeued
  std::optional<std::uint32_t> last_sequence;
  std::uint64_t drops = 0;

  std::string where(const char* what) const {
    return "libcamera camera " + cam->id() + ": " + what;
  }

  // libcamera's thread: hand over and return.
  void completed(lc::Request* r) {
    {
      std::lock_guard lock(mu);
      done.push_back(r);
    }
    const std::uint64_t one = 1;
    (void)::write(event_fd, &one, sizeof one);
  }

  void unmapAll() {
    for (auto& [fb, m] : maps)
      if (m.base != nullptr) ::munmap(m.base, m.length);
    maps.clear();
  }

  ~Impl() {
    if (running) cam->stop();
    cam->requestCompleted.disconnect(this);
    requests.clear();
    unmapAll();
    if (alloc && stream) alloc->free(stream);
    alloc.reset();
    if (acquired) cam->release();
    if (event_fd >= 0) ::close(event_fd);
  }
};

Result<std::vector<LibcameraInfo>> listLibcameraCameras() {
  auto mgr = manager();
  if (!mgr) return std::unexpected(mgr.error());
  std::vector<LibcameraInfo> out;
  for (const auto& c : (*mgr)->cameras()) {
    LibcameraInfo i{c->id(), {}};
    if (auto model = c->properties().get(lc::properties::Model)) i.model = *model;
    out.push_back(std::move(i));
  }
  return out;
}

Result<std::unique_ptr<LibcameraCamera>> LibcameraCamera::open(const std::string& id) {
  auto mgr = manager();
  if (!mgr) return std::unexpected(mgr.error());
  auto impl = std::make_unique<Impl>();
  impl->mgr = *mgr;
  const auto cams = impl->mgr->cameras();
  if (cams.empty()) return fail(ErrorCode::NotFound, "libcamera: no cameras");
  impl->cam = id.empty() ? cams.front() : impl->mgr->get(id);
  if (!impl->cam) return fail(ErrorCode::NotFound, "libcamera: no camera '" + id + "'");
  if (int rc = impl->cam->acquire(); rc != 0)
    return fail(codeForErrno(-rc),
                impl->where("acquire") + ": " + errnoText(-rc) + " (another process holds it?)");
  impl->acquired = true;
  impl->event_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (impl->event_fd < 0)
    return fail(ErrorCode::Io, impl->where("eventfd") + ": " + errnoText(errno));
  impl->cam->requestCompleted.connect(impl.get(), &Impl::completed);
  return std::unique_ptr<LibcameraCamera>(new LibcameraCamera(std::move(impl)));
}

LibcameraCamera::LibcameraCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LibcameraCamera::~LibcameraCamera() = default;

std::string LibcameraCamera::describe() const {
  return "libcamera " + impl_->cam->id();
}

std::uint64_t LibcameraCamera::drops() const {
  return impl_->drops;
}

Result<std::vector<CameraMode>> LibcameraCamera::listModes() {
  auto config = impl_->cam->generateConfiguration({lc::StreamRole::Raw});
  if (!config || config->empty())
    return fail(ErrorCode::Unsupported, impl_->where("generateConfiguration(Raw)") + " failed");
  std::vector<CameraMode> modes;
  const lc::StreamFormats& formats = config->at(0).formats();
  for (const lc::PixelFormat& pf : formats.pixelformats()) {
    const auto ours = fromLibcamera(pf);
    if (!ours) continue;
    for (const lc::Size& s : formats.sizes(pf))
      modes.push_back(CameraMode{s.width, s.height, *ours, 0});
  }
  return modes;
}

Result<void> LibcameraCamera::configure(const CameraConfig& c) {
  Impl& d = *impl_;
  if (d.running) return fail(ErrorCode::Busy, d.where("configure") + ": stop first");
  const auto pf = toLibcamera(c.format);
  if (!pf)
    return fail(ErrorCode::Unsupported, d.where("configure") + ": pixel format " +
                                            std::string(pixelFormatName(c.format)) +
                                            " has no libcamera 0.0.3 equivalent");
  if (c.external_trigger)
    return fail(ErrorCode::Unsupported,
                d.where("configure") + ": libcamera 0.0.3 has no external-trigger control");
  d.requests.clear();
  d.unmapAll();
  if (d.alloc && d.stream) d.alloc->free(d.stream);
  d.config = d.cam->generateConfiguration({lc::StreamRole::Raw});
  if (!d.config || d.config->empty())
    return fail(ErrorCode::Unsupported, d.where("generateConfiguration(Raw)") + " failed");
  lc::StreamConfiguration& sc = d.config->at(0);
  sc.pixelFormat = *pf;
  sc.size = lc::Size(c.width, c.height);
  sc.bufferCount = static_cast<unsigned>(std::max(2, c.buffers));
  if (d.config->validate() == lc::CameraConfiguration::Invalid)
    return fail(ErrorCode::InvalidArgument, d.where("validate") + ": configuration invalid");
  if (sc.pixelFormat != *pf || sc.size.width != c.width || sc.size.height != c.height)
    return fail(ErrorCode::InvalidArgument,
                d.where("validate") + ": asked for " + std::to_string(c.width) + "x" +
                    std::to_string(c.height) + " " + std::string(pixelFormatName(c.format)) +
                    ", the camera offers " + sc.toString());
  if (int rc = d.cam->configure(d.config.get()); rc != 0)
    return fail(codeForErrno(-rc), d.where("configure") + ": " + errnoText(-rc));
  d.stream = sc.stream();
  d.alloc = std::make_unique<lc::FrameBufferAllocator>(d.cam);
  if (int rc = d.alloc->allocate(d.stream); rc < 0)
    return fail(codeForErrno(-rc), d.where("allocate buffers") + ": " + errnoText(-rc));
  for (const auto& fb : d.alloc->buffers(d.stream)) {
    // Map plane 0 from the start of its dmabuf (mmap offsets must be page-aligned).
    const lc::FrameBuffer::Plane& p = fb->planes()[0];
    Mapping m;
    m.length = p.offset + p.length;
    m.base = ::mmap(nullptr, m.length, PROT_READ, MAP_SHARED, p.fd.get(), 0);
    if (m.base == MAP_FAILED) return fail(ErrorCode::Io, d.where("mmap") + ": " + errnoText(errno));
    m.data = static_cast<const std::uint8_t*>(m.base) + p.offset;
    d.maps[fb.get()] = m;
    std::unique_ptr<lc::Request> r = d.cam->createRequest(d.requests.size());
    if (!r) return fail(ErrorCode::Io, d.where("createRequest") + " failed");
    if (int rc = r->addBuffer(d.stream, fb.get()); rc != 0)
      return fail(codeForErrno(-rc), d.where("addBuffer") + ": " + errnoText(-rc));
    d.requests.push_back(std::move(r));
  }
  d.cfg = c;
  d.cfg.buffers = static_cast<int>(d.requests.size());
  return {};
}

Result<void> LibcameraCamera::start() {
  Impl& d = *impl_;
  if (d.requests.empty())
    return fail(ErrorCode::InvalidArgument, d.where("start") + ": configure first");
  lc::ControlList controls(lc::controls::controls);
  if (d.cfg.exposure.count() > 0) {
    controls.set(lc::controls::AeEnable, false);
    controls.set(lc::controls::ExposureTime,
                 static_cast<std::int32_t>(d.cfg.exposure.count() / 1000));
  }
  if (d.cfg.gain >= 0) controls.set(lc::controls::AnalogueGain, static_cast<float>(d.cfg.gain));
  if (d.cfg.frame_rate_hz > 0) {
    const auto us = static_cast<std::int64_t>(1e6 / d.cfg.frame_rate_hz);
    controls.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>({us, us}));
  }
  if (int rc = d.cam->start(&controls); rc != 0)
    return fail(codeForErrno(-rc), d.where("start") + ": " + errnoText(-rc));
  d.running = true;
  d.last_sequence.reset();
  for (auto& r : d.requests)
    if (int rc = d.cam->queueRequest(r.get()); rc != 0)
      return fail(codeForErrno(-rc), d.where("queueRequest") + ": " + errnoText(-rc));
  return {};
}

Result<void> LibcameraCamera::stop() {
  Impl& d = *impl_;
  if (!d.running) return {};
  d.running = false;
  const int rc = d.cam->stop();  // completes every pending request (cancelled)
  {
    std::lock_guard lock(d.mu);
    d.done.clear();
  }
  std::uint64_t n;
  while (::read(d.event_fd, &n, sizeof n) > 0) {
  }
  if (rc != 0) return fail(codeForErrno(-rc), d.where("stop") + ": " + errnoText(-rc));
  return {};
}

Result<std::optional<CapturedFrame>> LibcameraCamera::dequeue(sched::Nanos timeout) {
  Impl& d = *impl_;
  if (!d.running) return fail(ErrorCode::InvalidArgument, d.where("dequeue") + ": not started");
  while (true) {
    lc::Request* r = nullptr;
    {
      std::lock_guard lock(d.mu);
      if (!d.done.empty()) {
        r = d.done.front();
        d.done.pop_front();
      }
    }
    if (r == nullptr) {
      pollfd p{d.event_fd, POLLIN, 0};
      const int ms =
          static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
      const int n = ::poll(&p, 1, ms);
      if (n < 0 && errno != EINTR)
        return fail(ErrorCode::Io, d.where("poll") + ": " + errnoText(errno));
      std::uint64_t count;
      (void)::read(d.event_fd, &count, sizeof count);
      if (n == 0) return std::optional<CapturedFrame>{};
      timeout = sched::Nanos(0);  // woken: take what is there, wait no more
      continue;
    }
    if (r->status() == lc::Request::RequestCancelled) continue;
    lc::FrameBuffer* fb = r->buffers().begin()->second;
    const lc::FrameMetadata& md = fb->metadata();
    CapturedFrame f;
    f.buffer = static_cast<int>(r->cookie());
    f.width = d.cfg.width;
    f.height = d.cfg.height;
    f.stride = d.config->at(0).stride;
    f.format = d.cfg.format;
    const Mapping& m = d.maps[fb];
    const std::size_t used = md.planes().empty() ? 0 : md.planes()[0].bytesused;
    f.data = {m.data, used};
    if (auto ts = r->metadata().get(lc::controls::SensorTimestamp)) {
      f.timestamp = sched::atNanos(*ts);
      f.source = TimestampSource::StartOfExposure;
    } else {
      f.timestamp = sched::atNanos(static_cast<std::int64_t>(md.timestamp));
      f.source = TimestampSource::Unknown;
    }
    f.monotonic = true;
    f.sequence = md.sequence;
    f.corrupt = md.status != lc::FrameMetadata::FrameSuccess;
    if (d.last_sequence && md.sequence > *d.last_sequence + 1)
      f.dropped_before = md.sequence - *d.last_sequence - 1;
    d.last_sequence = md.sequence;
    d.drops += f.dropped_before + (f.corrupt ? 1 : 0);
    return std::optional<CapturedFrame>{f};
  }
}

Result<void> LibcameraCamera::release(const CapturedFrame& frame) {
  Impl& d = *impl_;
  if (!d.running) return {};
  if (frame.buffer < 0 || static_cast<std::size_t>(frame.buffer) >= d.requests.size())
    return fail(ErrorCode::InvalidArgument,
                d.where("release") + ": request " + std::to_string(frame.buffer) + " is not ours");
  lc::Request* r = d.requests[static_cast<std::size_t>(frame.buffer)].get();
  r->reuse(lc::Request::ReuseBuffers);
  if (int rc = d.cam->queueRequest(r); rc != 0)
    return fail(codeForErrno(-rc), d.where("queueRequest") + ": " + errnoText(-rc));
  return {};
}

}  // namespace procam::drivers
