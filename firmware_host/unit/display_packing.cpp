#include "firmware_host/unit/display_packing.hpp"

#include <array>

#include "render/bitplane_packer.hpp"
#include "render/plane_order.hpp"

namespace procam::unit {

std::uint32_t rendererPlaneWord(const cv::Mat& frame, int x, int y) {
  const std::uint8_t* px = frame.ptr<std::uint8_t>(y) + x * frame.channels();
  std::uint32_t word = 0;
  for (int k = 0; k < render::kVideoPlanes; ++k) {
    const render::PlaneLocation loc = render::planeLocation(k);
    word |= static_cast<std::uint32_t>((px[static_cast<int>(loc.channel)] >> loc.bit) & 1u) << k;
  }
  return word;
}

cv::Mat rendererFrameWords(const cv::Mat& frame) {
  cv::Mat words(frame.size(), CV_32SC1);
  for (int y = 0; y < frame.rows; ++y) {
    auto* row = words.ptr<std::uint32_t>(y);
    for (int x = 0; x < frame.cols; ++x) row[x] = rendererPlaneWord(frame, x, y);
  }
  return words;
}

std::expected<cv::Mat, std::string> packDriveImage(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes) {
  if (drive.type() != CV_8UC3 || drive.empty())
    return std::unexpected("pack: drive image: expected a non-empty CV_8UC3 (BGR drive levels)");
  if (!codes.empty() && (codes.type() != CV_32SC1 || codes.size() != drive.size()))
    return std::unexpected("pack: code words: expected CV_32SC1 of the drive image's size " +
                           std::to_string(drive.cols) + "x" + std::to_string(drive.rows));
  auto table = render::PackedSlotTable::make(slots);
  if (!table) return std::unexpected(table.error());
  using Role = render::PackedSlotTable::Role;
  const std::size_t groups = table->groups.size();
  cv::Mat out(drive.size(), CV_8UC4);
  std::array<int, render::kMaxLedGroups> level{}, coded{};
  for (int y = 0; y < drive.rows; ++y) {
    const auto* d = drive.ptr<cv::Vec3b>(y);
    const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
    auto* o = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < drive.cols; ++x) {
      const std::array<std::uint8_t, 3> rgb = {d[x][2], d[x][1], d[x][0]};
      const std::uint32_t code = c ? c[x] : 0u;
      for (std::size_t g = 0; g < groups; ++g) {
        level[g] = render::quantizeLevel(rgb, x, y, frame, table->groups[g]);
        coded[g] = 0;
      }
      for (const auto& e : table->slots)
        if (e.role == Role::Embedded)
          coded[static_cast<std::size_t>(e.group)] += (code >> e.index) & 1u;
      cv::Vec4b bytes(0, 0, 0, 255);
      for (std::size_t k = 0; k < table->slots.size(); ++k) {
        const auto& e = table->slots[k];
        bool on = false;
        switch (e.role) {
          case Role::Display:
            on = e.index < level[static_cast<std::size_t>(e.group)] -
                               coded[static_cast<std::size_t>(e.group)];
            break;
          case Role::Pattern:
          case Role::Embedded:
            on = (code >> e.index) & 1u;
            break;
          case Role::Complement:
            on = !((code >> e.index) & 1u);
            break;
          case Role::White:
            on = true;
            break;
          default:
            break;
        }
        if (!on) continue;
        const render::PlaneLocation loc = render::planeLocation(static_cast<int>(k));
        bytes[static_cast<int>(loc.channel)] |= static_cast<std::uint8_t>(1u << loc.bit);
      }
      o[x] = bytes;
    }
  }
  return out;
}

}  // namespace procam::unit
