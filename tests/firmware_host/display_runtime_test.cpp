// The run stage's fast paths against the slow ones they replace, on real inputs:
//  - packDriveWords (CPU packing straight into slot words, table-driven) equals
//    rendererFrameWords(packDriveImage(...)) bit for bit, for every frame of the default unit's
//    plan cycle and for a colour plan with embedded code planes, random drives and codes, with
//    each of its one-LED-group kernels (the AVX2 one at every drive sum, cell and phase);
//  - EyeImageCache (the eye's rays cast once) gives LightTransport::eyeImage's image exactly,
//    casts once for many images from one eye, and casts again when the board moves.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>

#include "firmware_host/display/display_packing.hpp"
#include "firmware_host/ground_truth/display_eye_cache.hpp"
#include "firmware_host/ground_truth/viewer_metrics.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

using sched::SlotRole;

cv::Mat randomDrive(cv::Size size, std::uint64_t seed) {
  cv::Mat d(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(d, cv::RNG::UNIFORM, 0, 256);
  return d;
}

cv::Mat randomCodes(cv::Size size, int patterns, std::uint64_t seed) {
  std::mt19937 rng(static_cast<std::uint32_t>(seed));
  cv::Mat c(size, CV_32SC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      c.at<std::uint32_t>(y, x) = static_cast<std::uint32_t>(rng()) & ((1u << patterns) - 1u);
  return c;
}

int differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(DisplayWordPacking, EqualsTheBytePackerOverTheDefaultPlansCycle) {
  auto office = test::loadOffice();
  ASSERT_TRUE(office) << office.error();
  const cv::Size size(61, 37);  // not a multiple of the 8x8 dither cell
  int checked = 0;
  for (std::size_t f = 0; f < office->plan.frames.size(); ++f) {
    const auto& fp = office->plan.frames[f];
    for (std::size_t j = 0; j < fp.projectors.size(); ++j) {
      const auto& slots = fp.projectors[j];
      const cv::Mat drive = randomDrive(size, f * 7 + j);
      const cv::Mat codes = randomCodes(size, office->plan.code_patterns, f * 11 + j);
      const auto frame = static_cast<std::int64_t>(f + 3 * j);  // dither phases vary
      auto bytes = packDriveImage(drive, slots, frame, codes);
      ASSERT_TRUE(bytes) << bytes.error();
      auto words = packDriveWords(drive, slots, frame, codes);
      ASSERT_TRUE(words) << words.error();
      ASSERT_EQ(words->type(), CV_32SC1);
      ASSERT_EQ(differing(*words, rendererFrameWords(*bytes)), 0) << "frame " << f << " proj " << j;
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(office->plan.frames.size() * 5));
}

// One LED group (the plans' usual case) is packed by tables over the code bits the frame looks
// at: the same words with embedded code planes, and through the general loop when the frame
// looks at more code bits than the tables take (here 8 embedded planes).
TEST(DisplayWordPacking, OneLedGroupByTablesEqualsTheBytePacker) {
  const std::uint8_t white_leds = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;
  for (int embedded : {2, 8}) {
    std::vector<sched::Slot> slots;
    const int display = 24 - 4 - embedded;
    for (int i = 0; i < display; ++i)
      slots.push_back({SlotRole::Display, white_leds, static_cast<std::int16_t>(i)});
    slots.push_back({SlotRole::Pattern, white_leds, 9});
    slots.push_back({SlotRole::Complement, white_leds, 9});
    for (int e = 0; e < embedded; ++e)
      slots.push_back({SlotRole::Pattern, white_leds, static_cast<std::int16_t>(e)});
    slots.push_back({SlotRole::White, white_leds, -1});
    slots.push_back({SlotRole::Black, white_leds, -1});
    const cv::Size size(40, 29);
    for (std::int64_t frame : {0, 5, 63, 64, 777}) {
      const cv::Mat drive = randomDrive(size, static_cast<std::uint64_t>(frame) + 3);
      const cv::Mat codes = randomCodes(size, 10, static_cast<std::uint64_t>(frame) + 4);
      auto bytes = packDriveImage(drive, slots, frame, codes);
      ASSERT_TRUE(bytes) << bytes.error();
      auto words = packDriveWords(drive, slots, frame, codes);
      ASSERT_TRUE(words) << words.error();
      EXPECT_EQ(differing(*words, rendererFrameWords(*bytes)), 0)
          << "frame " << frame << ", " << embedded << " embedded";
    }
  }
}

TEST(DisplayWordPacking, EqualsTheBytePackerWithColourGroupsAndEmbeddedPlanes) {
  // 7 green and 6 red display planes, a hidden pair, two embedded code planes in the green
  // group, a white and a black reference, a dark slot: 21 slots.
  std::vector<sched::Slot> slots;
  for (int i = 0; i < 7; ++i)
    slots.push_back({SlotRole::Display, sched::kLedGreen, static_cast<std::int16_t>(i)});
  for (int i = 0; i < 6; ++i)
    slots.push_back({SlotRole::Display, sched::kLedRed, static_cast<std::int16_t>(i)});
  slots.push_back({SlotRole::Pattern, sched::kLedGreen, 4});
  slots.push_back({SlotRole::Complement, sched::kLedGreen, 4});
  slots.push_back({SlotRole::Pattern, sched::kLedGreen, 1});  // embedded
  slots.push_back({SlotRole::Pattern, sched::kLedGreen, 7});  // embedded
  slots.push_back({SlotRole::White, sched::kLedGreen, -1});
  slots.push_back({SlotRole::Black, sched::kLedGreen, -1});
  slots.push_back({SlotRole::Dark, 0, -1});
  slots.push_back({SlotRole::Dark, 0, -1});
  const cv::Size size(40, 29);
  for (std::int64_t frame : {0, 1, 17, 63, 64, 1001}) {
    const cv::Mat drive = randomDrive(size, static_cast<std::uint64_t>(frame) + 5);
    const cv::Mat codes = randomCodes(size, 10, static_cast<std::uint64_t>(frame) + 9);
    auto bytes = packDriveImage(drive, slots, frame, codes);
    ASSERT_TRUE(bytes) << bytes.error();
    auto words = packDriveWords(drive, slots, frame, codes);
    ASSERT_TRUE(words) << words.error();
    EXPECT_EQ(differing(*words, rendererFrameWords(*bytes)), 0) << "frame " << frame;
    // Without codes both treat every code bit as 0.
    auto bytes0 = packDriveImage(drive, slots, frame, {});
    auto words0 = packDriveWords(drive, slots, frame, {});
    ASSERT_TRUE(bytes0 && words0);
    EXPECT_EQ(differing(*words0, rendererFrameWords(*bytes0)), 0) << "frame " << frame;
  }
  // Bad input is named like the byte packer's.
  auto bad = packDriveWords(cv::Mat(4, 4, CV_8UC1), slots, 0, {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("CV_8UC3"), std::string::npos) << bad.error();
  bad = packDriveWords(randomDrive({4, 4}, 1), slots, 0, cv::Mat(3, 4, CV_32SC1));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("4x4"), std::string::npos) << bad.error();
}

// One LED group's frame: n display planes (their slots in the order given by `shuffle`'s seed,
// so the lit word is no shifted mask), e embedded code planes (patterns 0..e-1), a hidden pair
// of pattern 9 if `pair`, and dark slots up to 24.
std::vector<sched::Slot> oneGroupSlots(std::uint8_t leds, int n, int e, bool pair,
                                       std::uint32_t shuffle) {
  std::vector<sched::Slot> slots;
  for (int i = 0; i < n; ++i)
    slots.push_back({SlotRole::Display, leds, static_cast<std::int16_t>(i)});
  for (int p = 0; p < e; ++p)
    slots.push_back({SlotRole::Pattern, leds, static_cast<std::int16_t>(p)});
  if (pair) {
    slots.push_back({SlotRole::Pattern, leds, 9});
    slots.push_back({SlotRole::Complement, leds, 9});
  }
  while (slots.size() < 24) slots.push_back({SlotRole::Dark, 0, -1});
  if (shuffle) std::shuffle(slots.begin(), slots.end(), std::mt19937(shuffle));
  return slots;
}

std::vector<PackKernel> kernelsHere() {
  std::vector<PackKernel> k = {PackKernel::kPortable, PackKernel::kAuto};
  if (packAvx2Available()) k.push_back(PackKernel::kAvx2);
  return k;
}

// Every kernel of the one-group path (the AVX2 one where this CPU has it) against the byte
// packer: widths that leave the 8-pixel steps a tail (and one narrower than a step), dither
// phases across the 64, with and without codes, up to 24 display planes.
TEST(DisplayWordPacking, EveryKernelEqualsTheBytePackerForOneLedGroup) {
  const std::uint8_t white = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;
  struct Plan {
    const char* name;
    std::vector<sched::Slot> slots;
  };
  std::vector<Plan> plans = {
      {"22 white and a hidden pair", oneGroupSlots(white, 22, 0, true, 0)},
      {"24 white, shuffled", oneGroupSlots(white, 24, 0, false, 5)},
      {"green, 2 embedded, a pair", oneGroupSlots(sched::kLedGreen, 18, 2, true, 6)},
      {"red+blue, 1 embedded", oneGroupSlots(sched::kLedRed | sched::kLedBlue, 10, 1, false, 7)},
  };
  // The default plan's frame with white and black references.
  plans.push_back({"white, black, 22 white", oneGroupSlots(white, 22, 0, false, 0)});
  plans.back().slots[22] = {SlotRole::White, white, -1};
  plans.back().slots[23] = {SlotRole::Black, 0, -1};
  int checked = 0;
  for (const Plan& plan : plans)
    for (cv::Size size : {cv::Size(37, 23), cv::Size(64, 9), cv::Size(5, 4)})
      for (std::int64_t frame : {0, 1, 2, 31, 63, 64, 101}) {
        const auto seed = static_cast<std::uint64_t>(frame * 31 + size.width);
        const cv::Mat drive = randomDrive(size, seed);
        for (const cv::Mat& codes : {randomCodes(size, 10, seed + 1), cv::Mat()}) {
          auto bytes = packDriveImage(drive, plan.slots, frame, codes);
          ASSERT_TRUE(bytes) << bytes.error();
          const cv::Mat expected = rendererFrameWords(*bytes);
          for (PackKernel kernel : kernelsHere()) {
            auto words = packDriveWords(drive, plan.slots, frame, codes, kernel);
            ASSERT_TRUE(words) << plan.name << ": " << words.error();
            ASSERT_EQ(differing(*words, expected), 0)
                << plan.name << ", " << size << ", frame " << frame << ", kernel "
                << static_cast<int>(kernel) << (codes.empty() ? ", no codes" : "");
            ++checked;
          }
        }
      }
  EXPECT_GE(checked, static_cast<int>(plans.size()) * 3 * 7 * 2 * 2);
}

// The AVX2 kernel computes the level from a float form of the level table: every drive sum a
// group can reach, at every dither cell, in every one of the 64 phases, gives the portable
// kernel's words (the channels outside the group hold noise, which the kernel must ignore).
TEST(DisplayWordPacking, Avx2KernelEqualsThePortableAtEverySumCellAndPhase) {
  if (!packAvx2Available()) GTEST_SKIP() << "this CPU lacks AVX2 or FMA";
  const std::uint8_t white = sched::kLedRed | sched::kLedGreen | sched::kLedBlue;
  struct Group {
    std::uint8_t leds;
    int n, e;  // display and embedded planes
  };
  for (const Group g :
       {Group{white, 22, 0}, Group{white, 24, 0}, Group{white, 18, 4},
        Group{sched::kLedGreen, 7, 0}, Group{sched::kLedRed | sched::kLedBlue, 12, 1}}) {
    const std::vector<sched::Slot> slots = oneGroupSlots(g.leds, g.n, g.e, g.n + g.e <= 22, 3);
    const std::array<std::uint8_t, 3> bgr_leds = {sched::kLedBlue, sched::kLedGreen,
                                                  sched::kLedRed};
    int reach = 0;
    for (std::uint8_t l : bgr_leds) reach += (g.leds & l) ? 255 : 0;
    // Pixel (x, y): dither cell (x & 7, y & 7), sum x / 8 over the group's channels; 5 more
    // columns for a tail.
    cv::Mat drive = randomDrive({8 * (reach + 1) + 5, 8}, static_cast<std::uint64_t>(g.leds));
    for (int y = 0; y < drive.rows; ++y)
      for (int x = 0; x < drive.cols; ++x) {
        int sum = std::min(x / 8, reach);
        for (int c = 0; c < 3; ++c) {
          if (!(g.leds & bgr_leds[static_cast<std::size_t>(c)])) continue;
          const int v = std::min(sum, 255);
          drive.at<cv::Vec3b>(y, x)[c] = static_cast<std::uint8_t>(v);
          sum -= v;
        }
      }
    const cv::Mat codes = randomCodes(drive.size(), 10, static_cast<std::uint64_t>(g.n));
    for (std::int64_t frame = 0; frame < 64; ++frame) {
      auto portable = packDriveWords(drive, slots, frame, codes, PackKernel::kPortable);
      auto avx2 = packDriveWords(drive, slots, frame, codes, PackKernel::kAvx2);
      ASSERT_TRUE(portable) << portable.error();
      ASSERT_TRUE(avx2) << avx2.error();
      ASSERT_EQ(differing(*avx2, *portable), 0)
          << "leds " << int(g.leds) << ", n " << g.n << ", e " << g.e << ", frame " << frame;
    }
  }
  // More than one LED group is the general loop's: asked for by name, the AVX2 kernel says so.
  std::vector<sched::Slot> two = oneGroupSlots(sched::kLedRed, 6, 0, false, 0);
  two[6] = {SlotRole::Display, sched::kLedGreen, 0};
  auto refused = packDriveWords(randomDrive({16, 2}, 1), two, 0, {}, PackKernel::kAvx2);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("one LED group"), std::string::npos) << refused.error();
}

TEST(DisplayEyeCache, EqualsTheLightTransportsEyeAndCastsOncePerEye) {
  auto office = test::loadOffice();
  ASSERT_TRUE(office) << office.error();
  hw::sim::OfficeWorld& world = *office->world;
  // The person walks in this office (a step a frame): the cache casts again whenever the scene
  // changed, and keeps the geometry while it did not.
  const auto eye =
      hw::sim::eyeLookingAt({1500, 500, 1650}, {1524, 3048, 1200}, cv::Size(96, 72), 60);
  hw::sim::LightTransport words_light(world);  // reads CV_32SC1 slot words
  EyeImageCache cache(world);
  const std::int64_t f0 = 30;
  std::vector<cv::Mat> frames;
  for (int j = 0; j < world.projectorCount(); ++j) {
    const cv::Size ps = world.projector(j).model.size;
    frames.push_back(randomCodes(ps, 24, static_cast<std::uint64_t>(j) + 40));
  }
  const std::uint64_t scene_before = world.sceneVersion();
  for (std::int64_t f = f0; f < f0 + 2; ++f) {
    auto fast = cache.image(eye, frames, f);
    ASSERT_TRUE(fast) << fast.error();
    // eyeImage casts afresh, at the same world time (the frame's middle).
    auto slow = viewFrame(words_light, frames, eye, f);
    ASSERT_TRUE(slow) << slow.error();
    ASSERT_EQ(fast->type(), CV_32FC1);
    EXPECT_EQ(cv::norm(*fast, *slow, cv::NORM_INF), 0.0) << "frame " << f;
    EXPECT_GT(cv::countNonZero(*fast > 0), eye.model.size.area() / 2);
  }
  // The walking person moved between the two frames' middles or not: either way the cache cast
  // once per scene state it saw.
  const std::uint64_t casts = cache.casts();
  EXPECT_GE(casts, 1u);
  EXPECT_LE(casts, 1u + (world.sceneVersion() - scene_before));
  // Another picture from the same eye and frame: no new cast.
  frames[0].setTo(cv::Scalar(0));
  auto again = cache.image(eye, frames, f0 + 1);
  ASSERT_TRUE(again);
  EXPECT_EQ(cache.casts(), casts);
  auto again_slow = viewFrame(words_light, frames, eye, f0 + 1);
  ASSERT_TRUE(again_slow);
  EXPECT_EQ(cv::norm(*again, *again_slow, cv::NORM_INF), 0.0);
  // The board moves: cast again, still equal.
  const auto& scene = world.scene();
  vision::Pose pose = scene.objectPose(scene.objectIndex("board"));
  pose.T[0] += 150;
  ASSERT_TRUE(world.moveObject("board", pose));
  auto moved = cache.image(eye, frames, f0 + 1);
  ASSERT_TRUE(moved);
  EXPECT_EQ(cache.casts(), casts + 1);
  auto moved_slow = viewFrame(words_light, frames, eye, f0 + 1);
  ASSERT_TRUE(moved_slow);
  EXPECT_EQ(cv::norm(*moved, *moved_slow, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(*moved, *again, cv::NORM_L1), 0.0) << "the board's move changed nothing";
  // Wrong frames are named.
  auto bad = cache.image(eye, {cv::Mat()}, f0);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("expected one per projector"), std::string::npos) << bad.error();
}

}  // namespace
}  // namespace procam::unit
