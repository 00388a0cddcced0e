// Packed frames to video channels, and mode selection by name.
#include <gtest/gtest.h>

#include "drivers/scanout.hpp"

namespace procam::drivers {
namespace {

TEST(Scanout, PackedPlanesGoToTheControllersChannels) {
  // One pixel: planes 0-7 = 0x11, 8-15 = 0x22, 16-23 = 0x33.
  const std::uint8_t packed[6] = {0x11, 0x22, 0x33, 0x01, 0x80, 0xFF};
  std::uint32_t out[2] = {};
  packedRowToXrgb(packed, out, PlaneOrder{});  // DLPC350: G 0-7, R 8-15, B 16-23
  EXPECT_EQ(out[0], 0x00221133u);              // XR24 word 0xXXRRGGBB
  EXPECT_EQ(out[1], 0x008001FFu);
  packedRowToXrgb(packed, out, PlaneOrder{Channel::Red, Channel::Green, Channel::Blue});
  EXPECT_EQ(out[0], 0x00112233u);
}

std::vector<DisplayModeInfo> modes() {
  return {{"1920x1080", 1920, 1080, 60.0, false},
          {"912x1140", 912, 1140, 60.0, true},
          {"912x1140", 912, 1140, 120.0, false},
          {"1280x800", 1280, 800, 59.94, false}};
}

TEST(Scanout, SelectsModeByName) {
  EXPECT_EQ(selectMode(modes(), "").value(), 1u);  // preferred
  EXPECT_EQ(selectMode(modes(), "912x1140").value(), 1u);
  EXPECT_EQ(selectMode(modes(), "912x1140@120").value(), 2u);
  EXPECT_EQ(selectMode(modes(), "1280x800@60").value(), 3u);  // within 0.5 Hz
  EXPECT_EQ(selectMode(modes(), "1920x1080").value(), 0u);
  auto bad = selectMode(modes(), "800x600");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("912x1140@120.00"), std::string::npos) << bad.error();
  EXPECT_FALSE(selectMode({}, "").has_value());
}

}  // namespace
}  // namespace procam::drivers
