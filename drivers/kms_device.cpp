#include "drivers/kms_device.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <vector>

namespace procam::drivers::kms {

Card::~Card() {
  if (fd_ >= 0) ::close(fd_);
}

Card& Card::operator=(Card&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

std::string connectorName(const drmModeConnector* c) {
  const char* type = drmModeGetConnectorTypeName(c->connector_type);
  return std::string(type ? type : "Unknown") + "-" + std::to_string(c->connector_type_id);
}

DisplayModeInfo modeInfo(const drmModeModeInfo& m) {
  DisplayModeInfo i;
  i.name = m.name;
  i.width = m.hdisplay;
  i.height = m.vdisplay;
  // Exact refresh from the timings (vrefresh is rounded to whole Hz).
  if (m.htotal != 0 && m.vtotal != 0)
    i.refresh_hz = m.clock * 1000.0 / (static_cast<double>(m.htotal) * m.vtotal);
  i.preferred = (m.type & DRM_MODE_TYPE_PREFERRED) != 0;
  return i;
}

namespace {

std::vector<std::string> cards(const std::string& wanted) {
  if (!wanted.empty()) return {wanted};
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    if (e.path().filename().string().rfind("card", 0) == 0) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::uint32_t findCrtc(int fd, drmModeRes* res, drmModeConnector* conn) {
  if (conn->encoder_id != 0) {
    if (drmModeEncoder* enc = drmModeGetEncoder(fd, conn->encoder_id)) {
      const std::uint32_t crtc = enc->crtc_id;
      drmModeFreeEncoder(enc);
      if (crtc != 0) return crtc;
    }
  }
  for (int e = 0; e < conn->count_encoders; ++e) {
    drmModeEncoder* enc = drmModeGetEncoder(fd, conn->encoders[e]);
    if (enc == nullptr) continue;
    for (int c = 0; c < res->count_crtcs; ++c)
      if (enc->possible_crtcs & (1u << c)) {
        drmModeFreeEncoder(enc);
        return res->crtcs[c];
      }
    drmModeFreeEncoder(enc);
  }
  return 0;
}

}  // namespace

Result<Output> openOutput(const std::string& card, const std::string& connector,
                          const std::string& mode) {
  const auto paths = cards(card);
  if (paths.empty()) return fail(ErrorCode::NotFound, "KMS: no /dev/dri/card*");
  Error last{ErrorCode::NotFound, "KMS: no connected connector" +
                                      (connector.empty() ? "" : " named '" + connector + "'")};
  for (const std::string& path : paths) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      last =
          Error{codeForErrno(err), path + ": cannot open: " + errnoText(err) +
                                       (err == EACCES ? " (add the user to the video group)" : "")};
      continue;
    }
    Card c(fd, path);
    drmModeRes* res = drmModeGetResources(fd);
    if (res == nullptr) {
      last = Error{ErrorCode::Unsupported, path + ": not a KMS device (no mode resources)"};
      continue;
    }
    for (int i = 0; i < res->count_connectors; ++i) {
      drmModeConnector* conn = drmModeGetConnector(fd, res->connectors[i]);
      if (conn == nullptr) continue;
      const std::string name = connectorName(conn);
      const bool named = connector.empty() || connector == name;
      if (!named || conn->connection != DRM_MODE_CONNECTED) {
        if (named && !connector.empty())
          last = Error{ErrorCode::NotFound, path + " " + name + ": not connected"};
        drmModeFreeConnector(conn);
        continue;
      }
      std::vector<DisplayModeInfo> infos;
      for (int m = 0; m < conn->count_modes; ++m) infos.push_back(modeInfo(conn->modes[m]));
      auto sel = selectMode(infos, mode);
      if (!sel) {
        last = Error{ErrorCode::InvalidArgument, path + " " + name + ": " + sel.error()};
        drmModeFreeConnector(conn);
        continue;
      }
      const std::uint32_t crtc = findCrtc(fd, res, conn);
      if (crtc == 0) {
        last = Error{ErrorCode::Busy, path + " " + name + ": no free CRTC"};
        drmModeFreeConnector(conn);
        continue;
      }
      Output out;
      out.connector_id = conn->connector_id;
      out.crtc_id = crtc;
      out.connector_name = name;
      out.mode = conn->modes[*sel];
      out.mode_info = infos[*sel];
      drmModeFreeConnector(conn);
      drmModeFreeResources(res);
      std::uint64_t mono = 0;
      if (drmGetCap(fd, DRM_CAP_TIMESTAMP_MONOTONIC, &mono) != 0 || mono == 0)
        return fail(
            ErrorCode::Unsupported,
            path + ": vblank timestamps are not CLOCK_MONOTONIC (DRM_CAP_TIMESTAMP_MONOTONIC)");
      out.card = std::move(c);
      return out;
    }
    drmModeFreeResources(res);
  }
  return std::unexpected(last);
}

Result<void> waitFlip(int fd, FlipEvent* event, sched::Nanos timeout, const std::string& where) {
  event->done = false;
  drmEventContext handler{};
  handler.version = 2;
  // `data` is the pointer given to drmModePageFlip: the caller's FlipEvent.
  handler.page_flip_handler = [](int, unsigned int seq, unsigned int sec, unsigned int usec,
                                 void* data) {
    auto* ev = static_cast<FlipEvent*>(data);
    ev->sequence = seq;
    ev->at = sched::atNanos(static_cast<std::int64_t>(sec) * 1'000'000'000 +
                            static_cast<std::int64_t>(usec) * 1'000);
    ev->done = true;
  };
  const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
  while (!event->done) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, ms);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail(ErrorCode::Io, where + ": poll: " + errnoText(errno));
    if (n == 0)
      return fail(ErrorCode::Timeout,
                  where + ": no page-flip event within " + std::to_string(ms) + " ms");
    if (drmHandleEvent(fd, &handler) != 0)
      return fail(ErrorCode::Io, where + ": drmHandleEvent: " + errnoText(errno));
  }
  return {};
}

}  // namespace procam::drivers::kms
