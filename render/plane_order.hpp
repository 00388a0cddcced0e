#pragma once
// Where each binary slot of a frame travels in the 24-bit video pixel: "bit k of the 24-bit RGB
// frame = slot k" (DESIGN.md), with the controller's own order of planes within the RGB word.
//
// This is the only place that order is written; the packer (GPU) and every decoder (CPU) read it
// from here. The DLPC350 order used is the one FACTS.md gives, still unconfirmed against TI's
// programmer's guide: planes 0-7 in the green byte, 8-15 in red, 16-23 in blue, each byte from
// its least significant bit. If the guide says otherwise, change kVideoPlaneOrder below.
#include <array>

namespace procam::render {

enum class VideoChannel : int { Red = 0, Green = 1, Blue = 2 };

struct PlaneLocation {
  VideoChannel channel;
  int bit;  // 0 = least significant bit of that channel's byte
};

inline constexpr int kVideoPlanes = 24;

namespace detail {
constexpr std::array<PlaneLocation, kVideoPlanes> dlpc350PlaneOrder() {
  std::array<PlaneLocation, kVideoPlanes> order{};
  for (int k = 0; k < kVideoPlanes; ++k) {
    const VideoChannel byte_order[3] = {VideoChannel::Green, VideoChannel::Red, VideoChannel::Blue};
    order[static_cast<std::size_t>(k)] = {byte_order[k / 8], k % 8};
  }
  return order;
}
}  // namespace detail

inline constexpr std::array<PlaneLocation, kVideoPlanes> kVideoPlaneOrder =
    detail::dlpc350PlaneOrder();

constexpr PlaneLocation planeLocation(int slot) {
  return kVideoPlaneOrder[static_cast<std::size_t>(slot)];
}

}  // namespace procam::render
