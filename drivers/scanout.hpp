#pragma once
// The projector's video input as the unit sees it: present one packed 24-bit frame at the next
// vertical blank and report when it went out. A packed frame holds, per pixel, the 24 slot planes
// of one projector frame (bit k = slot k, DESIGN.md); the scanout spreads those bits over the
// video port's R, G and B channels in the order the controller numbers its bit-planes.
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "drivers/error.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

// Which video channel carries planes 0-7, 8-15 and 16-23. DLPC350 (unconfirmed, FACTS.md):
// green 0-7, red 8-15, blue 16-23.
enum class Channel : std::uint8_t { Red, Green, Blue };
struct PlaneOrder {
  Channel planes_0_7 = Channel::Green;
  Channel planes_8_15 = Channel::Red;
  Channel planes_16_23 = Channel::Blue;
};

struct PackedFrameView {
  std::uint32_t width = 0, height = 0;
  std::uint32_t stride = 0;  // bytes per row; each pixel 3 bytes: planes 0-7, 8-15, 16-23
  std::span<const std::uint8_t> pixels;
};

// One row of packed pixels to XRGB8888 words (as DRM's little-endian XR24 stores them).
void packedRowToXrgb(std::span<const std::uint8_t> packed, std::span<std::uint32_t> out,
                     const PlaneOrder& order);

struct DisplayModeInfo {
  std::string name;  // "1280x800"
  std::uint32_t width = 0, height = 0;
  double refresh_hz = 0;
  bool preferred = false;
};
// "" (preferred, else first), "WxH", "WxH@R" (nearest refresh within 0.5 Hz), or a mode's name.
// Returns the index into `modes`.
std::expected<std::size_t, std::string> selectMode(const std::vector<DisplayModeInfo>& modes,
                                                   const std::string& wanted);

struct Presented {
  std::uint64_t frame = 0;   // frames presented by this scanout
  std::uint32_t vblank = 0;  // the display's vblank counter
  sched::TimePoint at{};     // when the frame started scanning out (monotonic)
};

class Scanout {
 public:
  virtual ~Scanout() = default;
  // Queues the frame for the next vertical blank and waits (up to `timeout`) until it is shown.
  virtual Result<Presented> present(const PackedFrameView& frame, sched::Nanos timeout) = 0;
  virtual std::uint32_t width() const = 0;
  virtual std::uint32_t height() const = 0;
  virtual double refreshHz() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace procam::drivers
