// Quantisation and packing on the GPU, decoded on the CPU: pattern planes add the same light at
// every pixel (I3), code planes carry the code words, display levels decode to exactly the
// quantised level, and the dither makes the average level track the drive.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include <opencv2/imgproc.hpp>

#include "render/bitplane_decode.hpp"
#include "render/bitplane_packer.hpp"
#include "render/plane_order.hpp"
#include "sched/plan_builder.hpp"
#include "tests/render/render_test_support.hpp"

namespace procam::render::test {
namespace {

using sched::Slot;
using sched::SlotRole;

class Packing : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (sharedContext(&why) == nullptr) GTEST_SKIP() << "no EGL: " << why;
    auto p = BitplanePacker::create();
    ASSERT_TRUE(p.has_value()) << (p ? "" : p.error());
    packer_ = std::move(*p);
    std::mt19937 rng(7);
    drive_rgba_ = cv::Mat(kH, kW, CV_8UC4);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        drive_rgba_.at<cv::Vec4b>(y, x) =
            cv::Vec4b(static_cast<uchar>(rng() % 256), static_cast<uchar>(rng() % 256),
                      static_cast<uchar>(rng() % 256), 255);
    words_ = cv::Mat(kH, kW, CV_32SC1);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) words_.at<int>(y, x) = static_cast<int>(rng() & 0x3ff);
  }

  // Packs one frame; returns the packed RGBA bytes.
  cv::Mat pack(const std::vector<Slot>& slots, std::int64_t frame, PackedSlotTable& table) {
    auto t = PackedSlotTable::make(slots);
    EXPECT_TRUE(t.has_value()) << (t ? "" : t.error());
    table = *t;
    cv::Mat bgra;
    cv::cvtColor(drive_rgba_, bgra, cv::COLOR_RGBA2BGRA);
    auto drive = uploadColor(bgra, false, Filter::Nearest);
    auto codes = uploadWords(words_);
    auto out = makeRenderTarget({kW, kH}, GL_RGBA8, false, Filter::Nearest);
    EXPECT_TRUE(drive && codes && out);
    packer_.draw(*drive, &*codes, table, frame, *out, cv::Rect(0, 0, kW, kH));
    return readRgba(*out);
  }

  // Level the CPU reference quantiser gives for a group at a pixel.
  int reference(const PackedSlotTable::Group& g, int x, int y, std::int64_t frame) const {
    const cv::Vec4b d = drive_rgba_.at<cv::Vec4b>(y, x);
    return quantizeLevel({d[0], d[1], d[2]}, x, y, frame, g);
  }

  static constexpr int kW = 64, kH = 48;
  BitplanePacker packer_;
  cv::Mat drive_rgba_, words_;
};

TEST(PlaneOrder, OneSlotPerBitAndTheDlpc350Bytes) {
  std::set<std::pair<int, int>> seen;
  for (int k = 0; k < kVideoPlanes; ++k)
    seen.insert({static_cast<int>(planeLocation(k).channel), planeLocation(k).bit});
  EXPECT_EQ(seen.size(), 24u);
  EXPECT_EQ(planeLocation(0).channel, VideoChannel::Green);
  EXPECT_EQ(planeLocation(8).channel, VideoChannel::Red);
  EXPECT_EQ(planeLocation(16).channel, VideoChannel::Blue);
  EXPECT_EQ(planeLocation(13).bit, 5);
}

TEST_F(Packing, Hidden1998PlanKeepsLightFlatAndDisplayLevelsExact) {
  sched::UnitTiming unit;
  unit.projectors.resize(1);
  unit.cameras.resize(1);
  sched::PlanRequest req;
  req.kind = sched::PlanKind::Hidden1998;
  req.display_leds = "rgb";
  auto plan = sched::buildPlan(req, unit);
  ASSERT_TRUE(plan.has_value()) << (plan ? "" : plan.error());
  int checked_frames = 0;
  for (std::size_t f = 0; f < plan->frames.size(); ++f) {
    const auto& slots = plan->frames[f].projectors[0];
    PackedSlotTable table;
    const cv::Mat packed = pack(slots, static_cast<std::int64_t>(f), table);
    int pairs = 0;
    cv::Mat capture_light(kH, kW, CV_32S, cv::Scalar(0));
    for (std::size_t k = 0; k < slots.size(); ++k) {
      const SlotRole r = slots[k].role;
      if (r != SlotRole::Pattern && r != SlotRole::Complement && r != SlotRole::White &&
          r != SlotRole::Black)
        continue;
      pairs += r == SlotRole::Pattern || r == SlotRole::White;
      cv::Mat bits;
      planeBits(packed, static_cast<int>(k)).convertTo(bits, CV_32S);
      capture_light += bits;
      if (r == SlotRole::Pattern) {
        for (int y = 0; y < kH; ++y)
          for (int x = 0; x < kW; ++x)
            ASSERT_EQ(bits.at<int>(y, x), (words_.at<int>(y, x) >> slots[k].index) & 1)
                << "pattern " << slots[k].index << " at " << x << "," << y;
      }
    }
    ASSERT_GT(pairs, 0);
    double lo, hi;
    cv::minMaxLoc(capture_light, &lo, &hi);
    EXPECT_EQ(lo, pairs) << "frame " << f << ": capture planes must add one plane per pair";
    EXPECT_EQ(hi, pairs) << "frame " << f;
    for (const auto& g : table.groups) {
      const cv::Mat level = countLit(packed, slots, {SlotRole::Display}, g.leds);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
          ASSERT_EQ(level.at<int>(y, x), reference(g, x, y, static_cast<std::int64_t>(f)))
              << "LED " << sched::ledName(g.leds) << " frame " << f << " pixel " << x << "," << y
              << " drive " << drive_rgba_.at<cv::Vec4b>(y, x) << " n " << g.display;
    }
    ++checked_frames;
  }
  EXPECT_EQ(checked_frames, static_cast<int>(plan->frames.size()));
}

TEST_F(Packing, DitherAverageTracksTheDrive) {
  // 20 green display planes: 21 levels. Over one 8x8 dither tile, and over 64 frames at one
  // pixel, the mean level equals drive * 20 to within half a threshold step (1/128 level).
  std::vector<Slot> slots;
  for (int i = 0; i < 20; ++i)
    slots.push_back({SlotRole::Display, sched::kLedGreen, static_cast<std::int16_t>(i)});
  for (int i = 20; i < 24; ++i) slots.push_back({SlotRole::Dark, 0, -1});
  const uchar level8 = 97;
  drive_rgba_.setTo(cv::Scalar(0, level8, 0, 255));
  const double target = level8 / 255.0 * 20;
  cv::Mat sum(kH, kW, CV_64F, cv::Scalar(0));
  for (int f = 0; f < 64; ++f) {
    PackedSlotTable table;
    const cv::Mat packed = pack(slots, f, table);
    cv::Mat level;
    countLit(packed, slots, {SlotRole::Display}, sched::kLedGreen).convertTo(level, CV_64F);
    if (f == 0) {
      const double tile = cv::mean(level(cv::Rect(8, 8, 8, 8)))[0];
      EXPECT_NEAR(tile, target, 1.0 / 128 + 1e-9);
      double lo, hi;
      cv::minMaxLoc(level, &lo, &hi);
      EXPECT_EQ(hi - lo, 1) << "dither uses the two levels around the drive only";
    }
    sum += level;
  }
  EXPECT_NEAR(sum.at<double>(5, 3) / 64, target, 1.0 / 128 + 1e-9);
}

TEST_F(Packing, EmbeddedCodeKeepsTheImageAtReducedRange) {
  // Pattern 3 without its complement in a green group of 15 display planes: the code rides in
  // the image (Cotting et al. 2004); the green light decodes to the quantised level whatever the
  // code bit, at the cost of 2/16 of the range.
  std::vector<Slot> slots;
  for (int i = 0; i < 15; ++i)
    slots.push_back({SlotRole::Display, sched::kLedGreen, static_cast<std::int16_t>(i)});
  slots.push_back({SlotRole::Pattern, sched::kLedGreen, 3});
  for (int i = 0; i < 8; ++i)
    slots.push_back({SlotRole::Display, sched::kLedRed, static_cast<std::int16_t>(i)});
  PackedSlotTable table;
  const cv::Mat packed = pack(slots, 5, table);
  const int g = table.groupOf(sched::kLedGreen);
  ASSERT_GE(g, 0);
  const auto& group = table.groups[static_cast<std::size_t>(g)];
  EXPECT_EQ(group.embedded, 1);
  EXPECT_DOUBLE_EQ(embeddingRangeLoss(group), 2.0 / 16.0);
  std::printf("embedded code: %d + %d green planes, range given up %.1f%%\n", group.display,
              group.embedded, 100 * embeddingRangeLoss(group));
  const cv::Mat light =
      countLit(packed, slots, {SlotRole::Display, SlotRole::Pattern}, sched::kLedGreen);
  const cv::Mat code = planeBits(packed, 15);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      ASSERT_EQ(code.at<uchar>(y, x), (words_.at<int>(y, x) >> 3) & 1);
      const int q = reference(group, x, y, 5);
      ASSERT_EQ(light.at<int>(y, x), q) << x << "," << y;
      ASSERT_GE(q, 1);
      ASSERT_LE(q, 15);
    }
}

TEST(PackedSlotTable, RefusesBrokenPlans) {
  std::vector<Slot> slots(24, Slot{SlotRole::Display, sched::kLedGreen, 0});  // index 0 repeated
  auto t = PackedSlotTable::make(slots);
  ASSERT_FALSE(t.has_value());
  EXPECT_NE(t.error().find("display index 0"), std::string::npos) << t.error();
  std::vector<Slot> lone{{SlotRole::Complement, sched::kLedGreen, 2}};
  EXPECT_FALSE(PackedSlotTable::make(lone).has_value());
}

}  // namespace
}  // namespace procam::render::test
