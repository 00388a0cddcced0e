#include "firmware_host/unit/cpu_frame_composer.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace procam::unit {

std::expected<CpuFrameComposer, std::string> CpuFrameComposer::create(
    const std::vector<cv::Size>& sizes, int code_patterns, bool references) {
  CpuFrameComposer c;
  c.sizes_ = sizes;
  for (const cv::Size& s : sizes) {
    // A display-only plan has no code set; its composer still needs one for the planes' sizes.
    auto set = makeUnitCodeSet(code_patterns > 0 ? code_patterns : 0, references, s);
    if (!set && code_patterns > 0) return std::unexpected(set.error());
    if (!set) {
      auto spec = vision::CodeSpec::make({.proj_width = s.width, .proj_height = s.height});
      if (!spec) return std::unexpected(spec.error());
      set = UnitCodeSet{*spec, {}, {}, {}, {}};
    }
    c.codes_.push_back(std::move(*set));
    c.drive_.push_back(cv::Mat(s, CV_8UC1, cv::Scalar(128)));
  }
  c.cache_.resize(sizes.size());
  return c;
}

std::expected<void, std::string> CpuFrameComposer::setGrey(int projector, double level) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("frame composer: projector " + std::to_string(projector) +
                           ": expected 0 to " + std::to_string(projectorCount() - 1));
  if (!(level >= 0.0 && level <= 1.0))
    return std::unexpected("frame composer: grey level " + std::to_string(level) +
                           ": expected 0 to 1");
  const auto p = static_cast<std::size_t>(projector);
  drive_[p] = cv::Mat(sizes_[p], CV_8UC1, cv::Scalar(std::lround(level * 255.0)));
  cache_[p].clear();
  return {};
}

std::expected<void, std::string> CpuFrameComposer::setImage(int projector, const cv::Mat& image) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("frame composer: projector " + std::to_string(projector) +
                           ": expected 0 to " + std::to_string(projectorCount() - 1));
  const auto p = static_cast<std::size_t>(projector);
  if (image.type() != CV_8UC1 || image.size() != sizes_[p])
    return std::unexpected("frame composer: image for projector " + std::to_string(projector) +
                           ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           " type " + std::to_string(image.type()) + ": expected CV_8UC1 " +
                           std::to_string(sizes_[p].width) + "x" +
                           std::to_string(sizes_[p].height));
  drive_[p] = image.clone();
  cache_[p].clear();
  return {};
}

std::expected<cv::Mat, std::string> CpuFrameComposer::compose(
    int projector, const std::vector<sched::Slot>& slots) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("frame composer: projector " + std::to_string(projector) +
                           ": expected 0 to " + std::to_string(projectorCount() - 1));
  if (slots.size() > 32)
    return std::unexpected("frame composer: " + std::to_string(slots.size()) +
                           " slots: expected at most 32 (bit k of the packed word = slot k)");
  const auto p = static_cast<std::size_t>(projector);
  auto& cache = cache_[p];
  for (const Cached& c : cache)
    if (c.slots == slots) return c.packed;

  const cv::Size size = sizes_[p];
  cv::Mat packed(size, CV_32SC1);
  // Display planes per LED group, so each group's levels are counted over its own planes.
  std::array<int, 8> group_planes{};
  for (const auto& s : slots)
    if (s.role == sched::SlotRole::Display) ++group_planes[s.leds & 7u];
  // Per group: a lookup from drive level to lit-plane count (thermometer threshold).
  std::array<std::array<std::uint8_t, 256>, 8> quant{};
  for (std::size_t g = 0; g < 8; ++g)
    for (int v = 0; v < 256; ++v)
      quant[g][static_cast<std::size_t>(v)] =
          static_cast<std::uint8_t>(std::lround(static_cast<double>(v) * group_planes[g] / 255.0));
  // All display slots at once: the word a drive level lights, over every LED group.
  std::array<std::uint32_t, 256> display_word{};
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const sched::Slot& s = slots[k];
    if (s.role != sched::SlotRole::Display) continue;
    const auto& q = quant[s.leds & 7u];
    for (std::size_t v = 0; v < 256; ++v)
      if (s.index < q[v]) display_word[v] |= 1u << k;
  }
  const cv::Mat& drive = drive_[p];
  for (int y = 0; y < size.height; ++y) {
    const std::uint8_t* d = drive.ptr<std::uint8_t>(y);
    auto* out = packed.ptr<std::uint32_t>(y);
    for (int x = 0; x < size.width; ++x) out[x] = display_word[d[x]];
  }
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const sched::Slot& s = slots[k];
    if (s.role == sched::SlotRole::Display) continue;
    const std::uint32_t bit = 1u << k;
    const cv::Mat plane = codes_[p].planeOf(s.role, s.index);
    if (plane.empty()) {
      if (s.role == sched::SlotRole::Pattern || s.role == sched::SlotRole::Complement)
        return std::unexpected("frame composer: slot " + std::to_string(k) + " shows pattern " +
                               std::to_string(s.index) + ": expected 0 to " +
                               std::to_string(codes_[p].patterns.size()) +
                               " - 1 (the unit's code set)");
      continue;  // dark
    }
    for (int y = 0; y < size.height; ++y) {
      const std::uint8_t* src = plane.ptr<std::uint8_t>(y);
      auto* out = packed.ptr<std::uint32_t>(y);
      for (int x = 0; x < size.width; ++x)
        if (src[x]) out[x] |= bit;
    }
  }
  if (cache.size() >= kCachePerProjector) cache.erase(cache.begin());
  cache.push_back({slots, packed});
  return packed;
}

}  // namespace procam::unit
