// The CPU frame composer's packed frames, checked bit by bit against the plan's slots: display
// slots as a thermometer code of the drive level over the LED group's planes, code slots as the
// code set's planes, dark slots off; and the unit's code set (pattern index -> code bit).
#include <gtest/gtest.h>

#include <bit>

#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/unit_codes.hpp"

namespace procam::unit {
namespace {

using sched::Slot;
using sched::SlotRole;

constexpr std::uint8_t kW = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;

// 22 display slots (white), then pattern 3 and its complement (the hidden plan's pair at 0).
std::vector<Slot> hiddenFrame(int pattern) {
  std::vector<Slot> s(24);
  s[0] = {SlotRole::Pattern, kW, static_cast<std::int16_t>(pattern)};
  s[1] = {SlotRole::Complement, kW, static_cast<std::int16_t>(pattern)};
  for (int k = 2; k < 24; ++k)
    s[static_cast<std::size_t>(k)] = {SlotRole::Display, kW, static_cast<std::int16_t>(k - 2)};
  return s;
}

TEST(UnitCodeSet, PatternIndexIsColumnBitMostSignificantFirst) {
  auto set = makeUnitCodeSet(10, true, {800, 600});
  ASSERT_TRUE(set) << set.error();
  ASSERT_EQ(set->frames.size(), 12u);
  EXPECT_EQ(set->frames[0].role, vision::FrameRole::kWhite);
  EXPECT_EQ(set->frames[1].role, vision::FrameRole::kBlack);
  EXPECT_EQ(set->tagOf(SlotRole::Pattern, 0)->bit, 9);
  EXPECT_EQ(set->tagOf(SlotRole::Pattern, 9)->bit, 0);
  EXPECT_FALSE(set->tagOf(SlotRole::Pattern, 10));
  EXPECT_FALSE(set->tagOf(SlotRole::Display, 0));
  // The plane of pattern p is the Gray word's bit, column by column.
  for (int x = 0; x < 800; x += 37)
    EXPECT_EQ(set->patterns[2].at<std::uint8_t>(5, x) != 0,
              ((set->spec.wordAt(vision::Axis::kCols, x) >> 7) & 1u) != 0)
        << x;
  auto bad = makeUnitCodeSet(7, true, {800, 600});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("code_patterns 7"), std::string::npos) << bad.error();
  auto both = makeUnitCodeSet(20, false, {800, 600});
  ASSERT_TRUE(both) << both.error();
  EXPECT_EQ(both->tagOf(SlotRole::Pattern, 10)->axis, vision::Axis::kRows);
}

TEST(CpuFrameComposer, GreyIsAThermometerOfDisplayPlanesAndCodesAreTheCodePlanes) {
  auto comp = CpuFrameComposer::create({{800, 600}}, 10, true);
  ASSERT_TRUE(comp) << comp.error();
  ASSERT_TRUE(comp->setGrey(0, 0.5));
  auto packed = comp->compose(0, hiddenFrame(3));
  ASSERT_TRUE(packed) << packed.error();
  ASSERT_EQ(packed->type(), CV_32SC1);
  const cv::Mat& code = comp->codes(0).patterns[3];
  for (int y = 0; y < 600; y += 61)
    for (int x = 0; x < 800; x += 13) {
      const auto w = static_cast<std::uint32_t>(packed->at<std::int32_t>(y, x));
      const bool bit = code.at<std::uint8_t>(y, x) != 0;
      EXPECT_EQ((w & 1u) != 0, bit);
      EXPECT_EQ((w & 2u) != 0, !bit);  // the complement: together one plane of light
      // 128/255 of 22 planes: 11 lit, display indices 0..10 (slots 2..12).
      EXPECT_EQ(w >> 2, (1u << 11) - 1u) << x << "," << y;
    }
  // The same slots again: the cached frame itself.
  auto again = comp->compose(0, hiddenFrame(3));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->data, packed->data);
  // An image drives each pixel's own level; 255 lights every display plane, 0 none.
  cv::Mat img(600, 800, CV_8UC1, cv::Scalar(0));
  img.colRange(400, 800).setTo(255);
  ASSERT_TRUE(comp->setImage(0, img));
  auto lit = comp->compose(0, hiddenFrame(3));
  ASSERT_TRUE(lit);
  EXPECT_EQ(static_cast<std::uint32_t>(lit->at<std::int32_t>(10, 100)) >> 2, 0u);
  EXPECT_EQ(std::popcount(static_cast<std::uint32_t>(lit->at<std::int32_t>(10, 700)) >> 2), 22);
  // Dark slots are off: a projector waiting its turn shows only its display planes.
  std::vector<Slot> dark = hiddenFrame(3);
  dark[0] = dark[1] = Slot{};
  auto d = comp->compose(0, dark);
  ASSERT_TRUE(d);
  EXPECT_EQ(static_cast<std::uint32_t>(d->at<std::int32_t>(10, 700)) & 3u, 0u);
}

TEST(CpuFrameComposer, BadInputIsNamed) {
  auto comp = CpuFrameComposer::create({{800, 600}}, 10, true);
  ASSERT_TRUE(comp);
  auto g = comp->setGrey(0, 1.5);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().find("1.5"), std::string::npos) << g.error();
  auto i = comp->setImage(0, cv::Mat::zeros(10, 10, CV_8UC1));
  ASSERT_FALSE(i);
  EXPECT_NE(i.error().find("expected CV_8UC1 800x600"), std::string::npos) << i.error();
  std::vector<Slot> s = hiddenFrame(3);
  s[0].index = 12;
  auto c = comp->compose(0, s);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("pattern 12"), std::string::npos) << c.error();
  EXPECT_FALSE(comp->compose(3, s));
}

}  // namespace
}  // namespace procam::unit
