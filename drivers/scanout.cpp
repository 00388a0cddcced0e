#include "drivers/scanout.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

namespace procam::drivers {

void packedRowToXrgb(std::span<const std::uint8_t> packed, std::span<std::uint32_t> out,
                     const PlaneOrder& order) {
  auto shift = [](Channel c) -> int {
    switch (c) {
      case Channel::Red:
        return 16;  // XR24: 0xXXRRGGBB in a little-endian word
      case Channel::Green:
        return 8;
      case Channel::Blue:
        return 0;
    }
    return 0;
  };
  const int s0 = shift(order.planes_0_7), s1 = shift(order.planes_8_15),
            s2 = shift(order.planes_16_23);
  const std::size_t n = std::min(out.size(), packed.size() / 3);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = (static_cast<std::uint32_t>(packed[3 * i]) << s0) |
             (static_cast<std::uint32_t>(packed[3 * i + 1]) << s1) |
             (static_cast<std::uint32_t>(packed[3 * i + 2]) << s2);
  }
}

std::expected<std::size_t, std::string> selectMode(const std::vector<DisplayModeInfo>& modes,
                                                   const std::string& wanted) {
  if (modes.empty()) return std::unexpected("connector lists no modes");
  if (wanted.empty()) {
    for (std::size_t i = 0; i < modes.size(); ++i)
      if (modes[i].preferred) return i;
    return 0;
  }
  unsigned w = 0, h = 0;
  double r = 0;
  char x = 0, at = 0;
  const int n = std::sscanf(wanted.c_str(), "%u%c%u%c%lf", &w, &x, &h, &at, &r);
  const bool sized = n >= 3 && x == 'x';
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const DisplayModeInfo& m = modes[i];
    bool ok = m.name == wanted;
    if (!ok && sized && m.width == w && m.height == h)
      ok = n < 5 || (at == '@' && std::abs(m.refresh_hz - r) < 0.5);
    if (!ok) continue;
    if (!best || (m.preferred && !modes[*best].preferred)) best = i;
  }
  if (best) return *best;
  std::string list;
  for (const auto& m : modes) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%ux%u@%.2f", list.empty() ? "" : ", ", m.width, m.height,
                  m.refresh_hz);
    list += buf;
  }
  return std::unexpected("mode '" + wanted + "': expected one of " + list);
}

}  // namespace procam::drivers
