#pragma once
// Shared KMS plumbing of the dumb-buffer and EGL scanouts: an owned DRM fd, connector/CRTC/mode
// lookup by name, and waiting for a page-flip event.
#include <xf86drmMode.h>

#include <cstdint>
#include <string>

#include "drivers/scanout.hpp"

namespace procam::drivers::kms {

// An open DRM card: closes on destruction.
class Card {
 public:
  Card() = default;
  explicit Card(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~Card();
  Card(Card&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  Card& operator=(Card&& o) noexcept;
  Card(const Card&) = delete;
  Card& operator=(const Card&) = delete;
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

struct Output {
  Card card;
  std::uint32_t connector_id = 0, crtc_id = 0;
  std::string connector_name;
  drmModeModeInfo mode{};
  DisplayModeInfo mode_info;
};

std::string connectorName(const drmModeConnector* c);
DisplayModeInfo modeInfo(const drmModeModeInfo& m);
// Opens the card and finds the connector, its CRTC and the mode.
Result<Output> openOutput(const std::string& card, const std::string& connector,
                          const std::string& mode);

// Filled by the page-flip event; its address is the flip's user data.
struct FlipEvent {
  std::uint32_t sequence = 0;
  sched::TimePoint at{};
  bool done = false;
};
// Handles DRM events until `event` (the user data of the pending flip) is done; Timeout when the
// flip does not complete in time.
Result<void> waitFlip(int fd, FlipEvent* event, sched::Nanos timeout, const std::string& where);

}  // namespace procam::drivers::kms
