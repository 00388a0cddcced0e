#include "drivers/kms_scanout.hpp"

#include <drm_fourcc.h>
#include <sys/mman.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <fcntl.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "drivers/kms_device.hpp"

namespace procam::drivers {

namespace {

// A dumb buffer with its framebuffer and CPU mapping; freed on destruction.
struct DumbBuffer {
  int fd = -1;
  std::uint32_t handle = 0, fb = 0, pitch = 0;
  std::uint64_t size = 0;
  void* map = nullptr;

  DumbBuffer() = default;
  DumbBuffer(const DumbBuffer&) = delete;
  DumbBuffer& operator=(const DumbBuffer&) = delete;
  ~DumbBuffer() {
    if (map != nullptr) ::munmap(map, size);
    if (fb != 0) drmModeRmFB(fd, fb);
    if (handle != 0) {
      drm_mode_destroy_dumb d{};
      d.handle = handle;
      drmIoctl(fd, DRM_IOCTL_MODE_DESTROY_DUMB, &d);
    }
  }

  Result<void> create(int card, std::uint32_t w, std::uint32_t h, const std::string& where) {
    fd = card;
    drm_mode_create_dumb c{};
    c.width = w;
    c.height = h;
    c.bpp = 32;
    if (drmIoctl(fd, DRM_IOCTL_MODE_CREATE_DUMB, &c) != 0)
      return fail(ErrorCode::Io, where + ": CREATE_DUMB " + std::to_string(w) + "x" +
                                     std::to_string(h) + ": " + errnoText(errno));
    handle = c.handle;
    pitch = c.pitch;
    size = c.size;
    const std::uint32_t handles[4] = {handle, 0, 0, 0}, pitches[4] = {pitch, 0, 0, 0},
                        offsets[4] = {0, 0, 0, 0};
    if (drmModeAddFB2(fd, w, h, DRM_FORMAT_XRGB8888, handles, pitches, offsets, &fb, 0) != 0)
      return fail(ErrorCode::Io, where + ": AddFB2 XRGB8888: " + errnoText(errno));
    drm_mode_map_dumb m{};
    m.handle = handle;
    if (drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &m) != 0)
      return fail(ErrorCode::Io, where + ": MAP_DUMB: " + errnoText(errno));
    map =
        ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, static_cast<off_t>(m.offset));
    if (map == MAP_FAILED) {
      map = nullptr;
      return fail(ErrorCode::Io, where + ": mmap dumb buffer: " + errnoText(errno));
    }
    std::memset(map, 0, size);
    return {};
  }
};

}  // namespace

struct KmsScanout::Impl {
  kms::Output out;
  PlaneOrder order;
  DumbBuffer buffers[2];
  int next = 0;
  bool crtc_set = false;
  drmModeCrtc* saved = nullptr;  // restored on close
  std::uint64_t frames = 0;
  kms::FlipEvent flip;

  std::string where() const { return out.card.path() + " " + out.connector_name; }

  ~Impl() {
    if (saved != nullptr) {
      drmModeSetCrtc(out.card.fd(), saved->crtc_id, saved->buffer_id, saved->x, saved->y,
                     &out.connector_id, 1, &saved->mode);
      drmModeFreeCrtc(saved);
    }
  }
};

Result<std::unique_ptr<KmsScanout>> KmsScanout::open(const KmsConfig& config) {
  auto out = kms::openOutput(config.card, config.connector, config.mode);
  if (!out) return std::unexpected(out.error());
  auto impl = std::make_unique<Impl>();
  impl->out = std::move(*out);
  impl->order = config.order;
  for (auto& b : impl->buffers)
    if (auto r = b.create(impl->out.card.fd(), impl->out.mode.hdisplay, impl->out.mode.vdisplay,
                          impl->where());
        !r)
      return std::unexpected(r.error());
  impl->saved = drmModeGetCrtc(impl->out.card.fd(), impl->out.crtc_id);
  return std::unique_ptr<KmsScanout>(new KmsScanout(std::move(impl)));
}

KmsScanout::KmsScanout(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KmsScanout::~KmsScanout() = default;

std::uint32_t KmsScanout::width() const {
  return impl_->out.mode.hdisplay;
}
std::uint32_t KmsScanout::height() const {
  return impl_->out.mode.vdisplay;
}
double KmsScanout::refreshHz() const {
  return impl_->out.mode_info.refresh_hz;
}
std::string KmsScanout::describe() const {
  return impl_->where() + " " + impl_->out.mode_info.name;
}

Result<Presented> KmsScanout::present(const PackedFrameView& f, sched::Nanos timeout) {
  Impl& d = *impl_;
  if (f.width != width() || f.height != height() ||
      f.pixels.size() < std::size_t{f.stride} * f.height || f.stride < f.width * 3)
    return fail(ErrorCode::InvalidArgument,
                describe() + ": packed frame " + std::to_string(f.width) + "x" +
                    std::to_string(f.height) + " (stride " + std::to_string(f.stride) + ", " +
                    std::to_string(f.pixels.size()) + " bytes): expected " +
                    std::to_string(width()) + "x" + std::to_string(height()));
  DumbBuffer& b = d.buffers[d.next];
  for (std::uint32_t y = 0; y < f.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(static_cast<std::uint8_t*>(b.map) +
                                                 std::size_t{y} * b.pitch);
    packedRowToXrgb(f.pixels.subspan(std::size_t{y} * f.stride, std::size_t{f.width} * 3),
                    {row, f.width}, d.order);
  }
  const int fd = d.out.card.fd();
  if (!d.crtc_set) {
    // The first frame sets the mode; it is shown from the next vblank on.
    if (drmModeSetCrtc(fd, d.out.crtc_id, b.fb, 0, 0, &d.out.connector_id, 1, &d.out.mode) != 0)
      return fail(ErrorCode::Io, describe() + ": SetCrtc: " + errnoText(errno) +
                                     (errno == EACCES ? " (another process is DRM master)" : ""));
    d.crtc_set = true;
    drmVBlank vb{};
    vb.request.type = static_cast<drmVBlankSeqType>(DRM_VBLANK_RELATIVE);
    vb.request.sequence = 1;
    if (drmWaitVBlank(fd, &vb) != 0)
      return fail(ErrorCode::Io, describe() + ": WaitVBlank: " + errnoText(errno));
    d.next ^= 1;
    return Presented{d.frames++, vb.reply.sequence,
                     sched::atNanos(static_cast<std::int64_t>(vb.reply.tval_sec) * 1'000'000'000 +
                                    static_cast<std::int64_t>(vb.reply.tval_usec) * 1'000)};
  }
  if (drmModePageFlip(fd, d.out.crtc_id, b.fb, DRM_MODE_PAGE_FLIP_EVENT, &d.flip) != 0)
    return fail(ErrorCode::Io, describe() + ": PageFlip: " + errnoText(errno));
  if (auto w = kms::waitFlip(fd, &d.flip, timeout, describe()); !w)
    return std::unexpected(w.error());
  d.next ^= 1;
  return Presented{d.frames++, d.flip.sequence, d.flip.at};
}

std::vector<KmsConnectorInfo> listKmsConnectors(std::vector<std::string>* problems) {
  std::vector<KmsConnectorInfo> out;
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    if (e.path().filename().string().rfind("card", 0) == 0) paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  for (const std::string& path : paths) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      if (problems) problems->push_back(path + ": " + errnoText(errno));
      continue;
    }
    kms::Card card(fd, path);
    drmModeRes* res = drmModeGetResources(fd);
    if (res == nullptr) continue;
    for (int i = 0; i < res->count_connectors; ++i) {
      drmModeConnector* c = drmModeGetConnector(fd, res->connectors[i]);
      if (c == nullptr) continue;
      KmsConnectorInfo info{path, kms::connectorName(c), c->connection == DRM_MODE_CONNECTED, {}};
      for (int m = 0; m < c->count_modes; ++m) info.modes.push_back(kms::modeInfo(c->modes[m]));
      drmModeFreeConnector(c);
      out.push_back(std::move(info));
    }
    drmModeFreeResources(res);
  }
  return out;
}

}  // namespace procam::drivers
