#include "render/bitplane_decode.hpp"

#include <algorithm>

#include "render/plane_order.hpp"

namespace procam::render {

cv::Mat planeBits(const cv::Mat& packed, int slot) {
  const PlaneLocation loc = planeLocation(slot);
  const int c = static_cast<int>(loc.channel);
  const int channels = packed.channels();
  cv::Mat out(packed.size(), CV_8U);
  for (int y = 0; y < packed.rows; ++y) {
    const std::uint8_t* s = packed.ptr<std::uint8_t>(y);
    std::uint8_t* d = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < packed.cols; ++x)
      d[x] = static_cast<std::uint8_t>((s[x * channels + c] >> loc.bit) & 1);
  }
  return out;
}

cv::Mat countLit(const cv::Mat& packed, const std::vector<sched::Slot>& slots,
                 std::initializer_list<sched::SlotRole> roles, std::uint8_t leds) {
  cv::Mat count(packed.size(), CV_32S, cv::Scalar(0));
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const auto& s = slots[k];
    if (s.leds != leds || std::find(roles.begin(), roles.end(), s.role) == roles.end()) continue;
    cv::Mat bits;
    planeBits(packed, static_cast<int>(k)).convertTo(bits, CV_32S);
    count += bits;
  }
  return count;
}

}  // namespace procam::render
