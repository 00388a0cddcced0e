// Motion inside a code set (vision/motion_mask.hpp, hidden_scan_stream.hpp) on
// synthetic captures whose truth is known exactly: the camera noise the thresholds come from,
// the two tests (references that differ, codes outside their references), and the hidden
// stream's masking and rejection of sets with a square that walks in, and with the room's light
// changed, against the same stream with the check off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/unit/unit_codes.hpp"
#include "sched/clock.hpp"
#include "vision/motion_mask.hpp"

namespace procam::unit {
namespace {

// A noisy 8-bit capture of a noise-free level map: variance read + gain x level, as a sensor's
// shot and read noise give (motion_mask.hpp), then rounded and clipped like a read-out.
cv::Mat noisy(const cv::Mat& level, double read_var, double gain, std::mt19937& rng) {
  cv::Mat out(level.size(), CV_8UC1);
  for (int y = 0; y < level.rows; ++y)
    for (int x = 0; x < level.cols; ++x) {
      const double l = level.at<float>(y, x);
      std::normal_distribution<double> n(l, std::sqrt(read_var + gain * l));
      out.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(std::lround(n(rng)));
    }
  return out;
}

// A scene of levels 5..245 in a ramp, so every part of the noise line is sampled.
cv::Mat ramp(cv::Size size) {
  cv::Mat m(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      m.at<float>(y, x) = 5.f + 240.f * static_cast<float>(x) / static_cast<float>(size.width);
  return m;
}

TEST(MotionNoise, TheNoiseLineIsRecoveredFromTwoCaptures) {
  std::mt19937 rng(7);
  const cv::Mat level = ramp({320, 240});
  const double read = 2.0, gain = 0.08;  // sigma 1.4 levels dark, 4.7 at 250
  const cv::Mat a = noisy(level, read, gain, rng), b = noisy(level, read, gain, rng);
  const vision::NoiseModel m = vision::estimateNoise(a, b);
  EXPECT_NEAR(m.sigma(10), std::sqrt(read + gain * 10), 0.1 * std::sqrt(read + gain * 10));
  EXPECT_NEAR(m.sigma(200), std::sqrt(read + gain * 200), 0.1 * std::sqrt(read + gain * 200));
  EXPECT_GT(m.samples, 70000u);

  // 5 % of the pixels changed between the captures (a person): the estimate barely moves.
  cv::Mat c = b.clone();
  c(cv::Rect(100, 0, 16, 240)) = cv::Scalar(255);
  const vision::NoiseModel robust = vision::estimateNoise(a, c);
  EXPECT_NEAR(robust.sigma(200), m.sigma(200), 0.2 * m.sigma(200));
}

TEST(MotionNoise, AStillSceneFlagsAlmostNothingAndAChangeIsFlaggedWhole) {
  std::mt19937 rng(11);
  const cv::Mat level = ramp({320, 240});
  const cv::Mat black_level(level.size(), CV_32F, cv::Scalar(3));
  const double read = 1.0, gain = 0.05;
  const cv::Mat w0 = noisy(level, read, gain, rng), w1 = noisy(level, read, gain, rng);
  const cv::Mat b0 = noisy(black_level, read, gain, rng), b1 = noisy(black_level, read, gain, rng);
  const vision::MotionOptions opt;
  const vision::NoiseModel noise = vision::estimateNoise(w0, w1, b0, b1);
  cv::Mat mask;
  vision::markReferenceChange(w0, b0, w1, b1, noise, opt, mask);
  // docs/surface_model_runtime.md publishes none (5 sigma over 76,800 pixels: 0.04 expected).
  std::printf("still pair: %d false pixels\n", cv::countNonZero(mask));
  EXPECT_EQ(cv::countNonZero(mask), 0) << "false motion in a still scene";

  // Something 12 sigma brighter in a 40x40 square: every pixel of it, nothing else.
  cv::Mat moved = level.clone();
  const cv::Rect square(140, 100, 40, 40);
  for (int y = square.y; y < square.br().y; ++y)
    for (int x = square.x; x < square.br().x; ++x) {
      float& l = moved.at<float>(y, x);
      l = std::min(
          250.f, l + 12.f * static_cast<float>(std::sqrt(2 * (read + gain * l))) + 0.02f * l + 2.f);
    }
  const cv::Mat w2 = noisy(moved, read, gain, rng);
  cv::Mat mask2;
  vision::markReferenceChange(w0, b0, w2, b1, noise, opt, mask2);
  EXPECT_EQ(cv::countNonZero(mask2(square)), square.area());
  std::printf("square: %d false pixels outside it\n", cv::countNonZero(mask2) - square.area());
  EXPECT_EQ(cv::countNonZero(mask2) - square.area(), 0);
}

TEST(MotionNoise, CodesOutsideTheirReferencesAreFlagged) {
  std::mt19937 rng(3);
  const cv::Size size(200, 100);
  const cv::Mat white_level(size, CV_32F, cv::Scalar(150)),
      black_level(size, CV_32F, cv::Scalar(8));
  const double read = 1.0, gain = 0.05;
  const cv::Mat white = noisy(white_level, read, gain, rng);
  const cv::Mat black = noisy(black_level, read, gain, rng);
  // A code plane: left half lit, right half dark; in columns 80-99 something brighter (240)
  // arrived where the plane is lit.
  cv::Mat code_level(size, CV_32F, cv::Scalar(8));
  code_level(cv::Rect(0, 0, 100, 100)) = cv::Scalar(150);
  code_level(cv::Rect(80, 0, 20, 100)) = cv::Scalar(240);
  const cv::Mat code = noisy(code_level, read, gain, rng);
  const vision::NoiseModel noise = vision::estimateNoiseFromCode(code, white, black);
  EXPECT_NEAR(noise.sigma(150), std::sqrt(read + gain * 150), 0.25 * std::sqrt(read + gain * 150));
  // Integer captures take a counting path; the same images as floats take the sorting one: the
  // same model to the last bit (the hidden scan's noise estimate must not change with speed).
  cv::Mat code_f, white_f, black_f;
  code.convertTo(code_f, CV_32F);
  white.convertTo(white_f, CV_32F);
  black.convertTo(black_f, CV_32F);
  const vision::NoiseModel by_floats = vision::estimateNoiseFromCode(code_f, white_f, black_f);
  EXPECT_EQ(noise.gain, by_floats.gain);
  EXPECT_EQ(noise.read_var, by_floats.read_var);
  EXPECT_EQ(noise.samples, by_floats.samples);
  cv::Mat mask;
  const std::size_t marked = vision::markOutsideReferences(code, white, black, noise, {}, mask);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(80, 0, 20, 100))), 2000);
  EXPECT_EQ(marked, 2000u);
}

// 8-bit captures are tested against integer bounds per reference level, wider ones against the
// thresholds themselves: the same pixels, on levels all over the range and a mask already
// partly set (those are not counted again).
TEST(MotionNoise, EightBitOutsideTestEqualsTheWideOne) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 255);
  const cv::Size size(160, 120);
  cv::Mat code(size, CV_8U), white(size, CV_8U), black(size, CV_8U);
  for (cv::Mat* m : {&code, &white, &black})
    for (auto it = m->begin<std::uint8_t>(); it != m->end<std::uint8_t>(); ++it)
      *it = static_cast<std::uint8_t>(level(rng));
  const vision::NoiseModel noise{.read_var = 1.0, .gain = 0.05, .samples = 1000};
  cv::Mat before = cv::Mat::zeros(size, CV_8U);
  before(cv::Rect(10, 10, 40, 30)) = cv::Scalar(255);
  cv::Mat code16, white16, black16;
  code.convertTo(code16, CV_16U);
  white.convertTo(white16, CV_16U);
  black.convertTo(black16, CV_16U);
  cv::Mat narrow = before.clone(), wide = before.clone();
  const std::size_t n8 = vision::markOutsideReferences(code, white, black, noise, {}, narrow);
  const std::size_t n16 = vision::markOutsideReferences(code16, white16, black16, noise, {}, wide);
  EXPECT_EQ(n8, n16);
  EXPECT_GT(n8, 1000u);
  EXPECT_EQ(cv::norm(narrow, wide, cv::NORM_INF), 0.0);
}

TEST(MotionNoise, AppliedMaskInvalidatesDecodedPixels) {
  vision::DecodeResult r;
  r.col = cv::Mat(4, 4, CV_32F, cv::Scalar(10));
  r.row = cv::Mat(4, 4, CV_32F, cv::Scalar(20));
  r.mask = cv::Mat(4, 4, CV_8U, cv::Scalar(255));
  r.confidence = cv::Mat(4, 4, CV_32F, cv::Scalar(0.5));
  r.col.at<float>(0, 0) = std::nanf("");
  r.mask.at<std::uint8_t>(0, 0) = 0;
  cv::Mat mask = cv::Mat::zeros(4, 4, CV_8U);
  mask.at<std::uint8_t>(0, 0) = 255;  // already invalid: not counted
  mask.at<std::uint8_t>(1, 2) = 255;
  EXPECT_EQ(vision::applyMotionMask(mask, r), 1u);
  EXPECT_TRUE(std::isnan(r.col.at<float>(1, 2)));
  EXPECT_TRUE(std::isnan(r.row.at<float>(1, 2)));
  EXPECT_EQ(r.mask.at<std::uint8_t>(1, 2), 0);
  EXPECT_EQ(r.confidence.at<float>(1, 2), 0.f);
  EXPECT_EQ(cv::countNonZero(r.mask), 14);
}

// The hidden stream on a synthetic unit: one 800x600 projector, one 80x60 camera whose pixel
// (x, y) sees projector pixel (10x + 5, 10y + 5) on a wall (white 120, black 6), the plan's set
// of 22 frames (white, black, 10 column and 10 row bits) repeated every 22 frames.
class HiddenMotion : public ::testing::Test {
 protected:
  static constexpr int kFrames = 22;
  const cv::Size cam{80, 60}, proj{800, 600};
  const cv::Rect square{20, 10, 20, 20};  // where the "person" stands, in camera pixels

  void SetUp() override {
    auto set = makeUnitCodeSet(20, true, proj);
    ASSERT_TRUE(set) << set.error();
    codes_ = std::move(*set);
  }

  // The capture of frame f of the cycle. `person`: inside the square the camera sees a nearer,
  // brighter surface (white 230) lit by projector pixel 300 columns further on. `light`: the
  // room's light scaled (a lamp switched on).
  cv::Mat capture(int f, bool person, double light = 1.0) { return captureOf(f, person, light, 0); }
  // `oblique` > 0: the person's surface spans that many projector columns a camera pixel (seen
  // at a grazing angle, like the board from the desk projector), and the camera blurs (sigma
  // 0.5 px, the simulated office's defocus), so its pixels near stripe edges are partly lit.
  cv::Mat captureOf(int f, bool person, double light, int oblique) {
    const int i = f % kFrames;
    const sched::SlotRole role = i == 0   ? sched::SlotRole::White
                                 : i == 1 ? sched::SlotRole::Black
                                          : sched::SlotRole::Pattern;
    const cv::Mat plane = codes_.planeOf(role, i - 2);
    cv::Mat level(cam, CV_32F);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const bool on_person = person && square.contains({x, y});
        const int px = oblique > 0 && on_person ? 5 + oblique * (x - square.x)
                                                : 10 * x + 5 + (on_person ? 300 : 0),
                  py = 10 * y + 5;
        const bool lit = plane.at<std::uint8_t>(py, px % proj.width) != 0;
        const double w = on_person ? 230 : 120, b = 6;
        level.at<float>(y, x) = static_cast<float>(light * (lit ? w : b));
      }
    if (oblique > 0) cv::GaussianBlur(level, level, {5, 5}, 0.5);
    return noisy(level, 0.5, 0.04, rng_);
  }

  MatchedCapture matched(int f, const cv::Mat& image) const {
    MatchedCapture c;
    c.camera = 0;
    c.projector = 0;
    c.frame = f;
    const int i = f % kFrames;
    c.role = i == 0 ? sched::SlotRole::White
                    : (i == 1 ? sched::SlotRole::Black : sched::SlotRole::Pattern);
    c.pattern = i >= 2 ? i - 2 : -1;
    c.valid = true;
    c.image = image;
    return c;
  }

  HiddenScanStream stream(bool motion, double edge_margin_camera_pixels = 2.0) {
    vision::MotionOptions m;
    m.enabled = motion;
    m.edge_margin_camera_pixels = edge_margin_camera_pixels;
    auto s = HiddenScanStream::create(
        {cam}, {proj}, 20, true, kFrames, CV_8U, vision::DecodeOptions{.shadow_threshold = 10},
        [this](const DecodedSet& d) {
          sets_.push_back({d.first_frame, d.maps->col.clone()});
        },
        m);
    EXPECT_TRUE(s) << s.error();
    return std::move(*s);
  }

  // Columns within a projector pixel of the truth over `where`: the wall's (10 x + 5), or with
  // `offset` 305 the person's surface.
  static int rightColumns(const cv::Mat& col, const cv::Rect& where, int offset = 5) {
    int n = 0;
    for (int y = where.y; y < where.br().y; ++y)
      for (int x = where.x; x < where.br().x; ++x)
        if (std::abs(col.at<float>(y, x) - static_cast<float>(10 * x + offset)) <= 1.0f) ++n;
    return n;
  }
  static int decodedIn(const cv::Mat& col, const cv::Rect& where) {
    int n = 0;
    for (int y = where.y; y < where.br().y; ++y)
      for (int x = where.x; x < where.br().x; ++x)
        if (!std::isnan(col.at<float>(y, x))) ++n;
    return n;
  }

  struct Set {
    std::int64_t first;
    cv::Mat col;
  };
  UnitCodeSet codes_;
  std::mt19937 rng_{5};
  std::vector<Set> sets_;
};

TEST_F(HiddenMotion, AStillWallDecodesWholeAndNothingIsMasked) {
  auto s = stream(true);
  for (int f = 0; f < 3 * kFrames; ++f) s.consume(matched(f, capture(f, false)));
  ASSERT_EQ(sets_.size(), 3u);
  const cv::Rect all(0, 0, cam.width, cam.height);
  for (const auto& set : sets_) EXPECT_GE(rightColumns(set.col, all), all.area() - 2);
  EXPECT_EQ(s.counters().motion_checked, 3u);
  EXPECT_EQ(s.counters().without_neighbour, 1u);
  EXPECT_LE(s.counters().motion_masked, 2u);
  EXPECT_EQ(s.counters().motion_rejected, 0u);
}

// Set 1 (frames 22-43): the person walks into the square at frame 30, during the codes. Set 2:
// they stand there from before its references (which differ from set 1's). Set 3: still there.
TEST_F(HiddenMotion, APersonArrivingDuringASetIsMaskedAndModelledOnceStill) {
  auto on = stream(true);
  auto off = stream(false);
  auto feed = [&](HiddenScanStream& s) {
    std::mt19937 keep = rng_;  // both streams see the same captures
    for (int f = 0; f < 4 * kFrames; ++f) s.consume(matched(f, capture(f, f >= 30)));
    rng_ = keep;
  };
  feed(off);
  ASSERT_EQ(sets_.size(), 4u);
  // Without the check, the set the person walked into holds codes of neither surface.
  const int smeared = square.area() - rightColumns(sets_[1].col, square) -
                      (square.area() - decodedIn(sets_[1].col, square));
  EXPECT_GT(smeared, square.area() / 2) << "the synthetic person must corrupt the codes";
  sets_.clear();

  feed(on);
  ASSERT_EQ(sets_.size(), 4u);
  const cv::Rect all(0, 0, cam.width, cam.height);
  // Set 0: nothing moved.
  EXPECT_GE(rightColumns(sets_[0].col, all), all.area() - 2);
  // Set 1: the person arrived during the codes (brighter than the white reference): masked.
  EXPECT_EQ(decodedIn(sets_[1].col, square), 0);
  EXPECT_GE(rightColumns(sets_[1].col, all), all.area() - square.area() - 2);
  // Sets 2 and 3: they stood still from before set 2's references; set 2's differ from set 1's,
  // but its codes agree with its own references: the person's surface (300 columns on) is
  // modelled from set 2, not a cycle later.
  for (std::size_t i : {2u, 3u}) {
    EXPECT_GE(rightColumns(sets_[i].col, square, 305), square.area() - 2) << "set " << i;
  }
  const auto area = static_cast<std::uint64_t>(square.area());
  EXPECT_GE(on.counters().motion_masked, area);
  EXPECT_LE(on.counters().motion_masked, area + 6);
  EXPECT_GE(on.counters().motion_changes_accepted, area - 2);
  EXPECT_LE(on.counters().motion_changes_accepted, area + 6);
  EXPECT_EQ(on.counters().motion_rejected, 0u);
}

// A surface that is there from set 1's first frame on (a board put down between two sets): set
// 1's references differ from set 0's, its codes agree with them: modelled at once.
TEST_F(HiddenMotion, ASurfaceChangedBetweenSetsIsModelledFromTheFirstSetAfter) {
  auto s = stream(true);
  for (int f = 0; f < 3 * kFrames; ++f) s.consume(matched(f, capture(f, f >= kFrames)));
  ASSERT_EQ(sets_.size(), 3u);
  for (std::size_t i : {1u, 2u}) {
    EXPECT_GE(rightColumns(sets_[i].col, square, 305), square.area() - 2) << "set " << i;
  }
  const auto area = static_cast<std::uint64_t>(square.area());
  EXPECT_LE(s.counters().motion_masked, 4u);
  EXPECT_GE(s.counters().motion_changes_accepted, area - 2);
  EXPECT_LE(s.counters().motion_changes_accepted, area + 4);
}

// The person stands in the square for set 1's references and its first two code planes, then
// leaves (frame 26, the third column plane): set 1's references differ from set 0's, and its
// later coarse planes see the wall (lit 120) between the person's white (230) and black (6).
TEST_F(HiddenMotion, ASurfaceThatChangedBetweenSetsAndMovesDuringOneIsMasked) {
  auto feed = [&](HiddenScanStream& s) {
    std::mt19937 keep = rng_;  // both streams see the same captures
    for (int f = 0; f < 3 * kFrames; ++f)
      s.consume(matched(f, capture(f, f >= kFrames && f < kFrames + 4)));
    rng_ = keep;
  };
  // No plane tested (every pixel taken to be nearer an edge than the margin): the changed pixels'
  // only test is against the references, which the departing person passes; their codes mix.
  // The decoder itself refuses most of the square (the wall's lit 120 is near the person's
  // midpoint, 118); what it decodes there is wrong (21 pixels with this seed).
  auto unchecked = stream(true, 1e9);
  feed(unchecked);
  ASSERT_EQ(sets_.size(), 3u);
  std::printf("no plane tested: %d wrong codes in the square\n",
              decodedIn(sets_[1].col, square) - rightColumns(sets_[1].col, square));
  // docs/surface_model_runtime.md publishes the 21 (what the test prevents: held at 21 / 1.5).
  EXPECT_GE(decodedIn(sets_[1].col, square) - rightColumns(sets_[1].col, square), 14)
      << "the departing person must corrupt codes the edge-aware test guards";
  sets_.clear();

  auto s = stream(true);
  feed(s);
  ASSERT_EQ(sets_.size(), 3u);
  // What could still decode in the square is where the wall is dark on every plane tested
  // after the person left: there it looks like the person's black (6 pixels with the
  // stripe-width rule before this one; none now, as docs/surface_model_runtime.md publishes);
  // the next set, still, models the wall there.
  std::printf("checked: %d pixels decoded in the square\n", decodedIn(sets_[1].col, square));
  EXPECT_EQ(decodedIn(sets_[1].col, square), 0);
  const cv::Rect all(0, 0, cam.width, cam.height);
  EXPECT_GE(rightColumns(sets_[1].col, all), all.area() - square.area() - 2);
  // Set 2: the wall again, its references differ from set 1's, its codes agree: modelled.
  EXPECT_GE(rightColumns(sets_[2].col, all), all.area() - 2);
  EXPECT_EQ(s.counters().motion_rejected, 0u);
}

// The stream joins mid-pass (frame 7, as a run does whose first captures fell in the frame
// lock's warm-up) and the square changes at frame 22, between passes. Frames 7-21 must not be
// completed by the next pass's 0-6: that set would hold codes of both surfaces (in procamd's job
// the desk's sets straddled every cycle so, and the moved board was modelled a cycle late).
TEST_F(HiddenMotion, ASetStartsAtThePassesFirstFrame) {
  auto s = stream(true);
  for (int f = 7; f < 3 * kFrames; ++f) s.consume(matched(f, capture(f, f >= kFrames)));
  ASSERT_EQ(sets_.size(), 2u);
  EXPECT_EQ(sets_[0].first, kFrames);
  EXPECT_EQ(sets_[1].first, 2 * kFrames);
  EXPECT_EQ(s.counters().unaligned, static_cast<std::uint64_t>(kFrames - 7));
  EXPECT_EQ(s.counters().restarted, 0u);
  const cv::Rect all(0, 0, cam.width, cam.height);
  for (const auto& set : sets_) {
    int person = 0;
    for (int y = square.y; y < square.br().y; ++y)
      for (int x = square.x; x < square.br().x; ++x)
        if (std::abs(set.col.at<float>(y, x) - static_cast<float>(10 * x + 305)) <= 1.0f) ++person;
    EXPECT_GE(person, square.area() - 2);
    EXPECT_GE(rightColumns(set.col, all), all.area() - square.area() - 2);
  }
}

// An oblique surface (28 projector columns a camera pixel, nearly three times the view's
// average) arrives between sets and stays: set 1's references differ from set 0's, its codes
// agree with them. Blurred, its pixels next to a stripe edge are partly lit (the moved board in
// procamd's job lost 569 of its 1,570 changed pixels so to the earlier stripe-width rule);
// the edges at each pixel's own decoded code, at its own footprint, keep it whole inside its
// border (whose pixels mix the two surfaces).
TEST_F(HiddenMotion, AnObliqueSurfaceArrivedBetweenSetsIsKeptWhole) {
  auto s = stream(true);
  constexpr int kOblique = 28;
  for (int f = 0; f < 3 * kFrames; ++f)
    s.consume(matched(f, captureOf(f, f >= kFrames, 1.0, kOblique)));
  ASSERT_EQ(sets_.size(), 3u);
  int kept = 0, right = 0;
  const cv::Rect inner(square.x + 1, square.y + 1, square.width - 2, square.height - 2);
  for (int y = inner.y; y < inner.br().y; ++y)
    for (int x = inner.x; x < inner.br().x; ++x) {
      const float c = sets_[1].col.at<float>(y, x);
      if (std::isnan(c)) continue;
      ++kept;
      if (std::abs(c - static_cast<float>(5 + kOblique * (x - square.x))) <= 2.0f) ++right;
    }
  // Columns 0-19 of the square cover projector columns 5-537 at 28 a pixel.
  EXPECT_GE(kept, inner.area() * 97 / 100);
  EXPECT_GE(right, kept - 4);
  EXPECT_EQ(s.counters().motion_rejected, 0u);
}

TEST(MotionEdges, StripeDistancesAndFootprintsComeFromThePlaneAndTheCodes) {
  cv::Mat plane(4, 64, CV_8UC1, cv::Scalar(0));
  plane(cv::Rect(32, 0, 32, 4)) = cv::Scalar(255);  // an edge between columns 31 and 32
  const auto d = vision::stripeEdgeDistance(plane, vision::Axis::kCols);
  ASSERT_EQ(d.size(), 64u);
  EXPECT_FLOAT_EQ(d[0], 0.5f);  // the image's end is an edge: the light ends there
  EXPECT_FLOAT_EQ(d[10], 10.5f);
  EXPECT_FLOAT_EQ(d[31], 0.5f);
  EXPECT_FLOAT_EQ(d[32], 0.5f);
  EXPECT_FLOAT_EQ(d[40], 8.5f);
  EXPECT_EQ(vision::stripeEdgeDistance(plane, vision::Axis::kRows).size(), 4u);

  // Codes 3.5 projector px a camera pixel across, 1.5 down: linear, taken as they are even
  // above the cap; one wild code (a pixel of mixed codes) caps its neighbours' footprint.
  cv::Mat coord(8, 8, CV_32F);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) coord.at<float>(y, x) = 3.5f * x + 1.5f * y + 10.f;
  cv::Mat f = vision::codeFootprint(coord, 2.0);
  EXPECT_NEAR(f.at<float>(4, 4), std::hypot(3.5, 1.5), 1e-4);
  EXPECT_FLOAT_EQ(f.at<float>(0, 0), 2.0f);  // one-sided at the border: not known linear, capped
  coord.at<float>(4, 4) = 500.f;
  f = vision::codeFootprint(coord, 2.0);
  EXPECT_FLOAT_EQ(f.at<float>(4, 5), 2.0f);
  coord.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NEAR(vision::codeFootprint(coord, 2.0).at<float>(6, 6), std::hypot(3.5, 1.5), 1e-4);
}

TEST_F(HiddenMotion, ASetWhoseLightChangedDuringItIsRejectedWhole) {
  auto s = stream(true);
  for (int f = 0; f < 3 * kFrames; ++f)
    s.consume(matched(f, capture(f, false, f >= kFrames + 8 ? 1.4 : 1.0)));
  // Set 1's codes from frame 30 on are brighter than its white everywhere they are lit: not
  // handed on. Set 2's references differ from set 1's, but its codes agree with them: whole.
  ASSERT_EQ(sets_.size(), 2u);
  EXPECT_EQ(sets_[0].first, 0);
  EXPECT_EQ(sets_[1].first, 2 * kFrames);
  EXPECT_EQ(s.counters().motion_rejected, 1u);
  const cv::Rect all(0, 0, cam.width, cam.height);
  EXPECT_GE(rightColumns(sets_[1].col, all), all.area() - 2);
}

TEST_F(HiddenMotion, ALightChangedBetweenSetsIsAccepted) {
  auto s = stream(true);
  for (int f = 0; f < 3 * kFrames; ++f)
    s.consume(matched(f, capture(f, false, f >= kFrames ? 1.4 : 1.0)));
  // Set 1's references differ from set 0's everywhere they are lit, but the light was steady
  // through the set: its codes are right and it is handed on whole.
  ASSERT_EQ(sets_.size(), 3u);
  const cv::Rect all(0, 0, cam.width, cam.height);
  for (const auto& set : sets_) EXPECT_GE(rightColumns(set.col, all), all.area() - 2);
  EXPECT_EQ(s.counters().motion_rejected, 0u);
  EXPECT_LE(s.counters().motion_masked, 4u);
  EXPECT_GE(s.counters().motion_changes_accepted, static_cast<std::uint64_t>(all.area()) - 2);
}

// A clock whose every reading is a microsecond after the last: a step read before and after
// costs 1 us, whatever the host (a charged clock's thread time ticks coarsely on some hosts).
class SteppingClock final : public sched::Clock {
 public:
  sched::TimePoint now() const override { return sched::atNanos(t_ += 1'000); }
  sched::TimePoint sleepUntil(sched::TimePoint deadline) override { return deadline; }
  std::unique_ptr<sched::Signal> makeSignal() override { return nullptr; }
  std::unique_ptr<sched::Seat> reserveSeat(sched::WakeLatency*) override { return nullptr; }
  bool simulated() const override { return true; }

 private:
  mutable std::int64_t t_ = 0;
};

// A set's heavier steps queued (accept) give the sets consume() gives, whenever they run: here
// one step a frame (a budget of two readings of a stepping clock), so that a set's completion
// (its finish, the changed pixels' tests of the board that came between sets and left during
// one, the hand-on) is still queued when the pair's next set begins and is run then, before the
// pair takes that capture.
TEST_F(HiddenMotion, QueuedStepsGiveTheSetsConsumeGivesWheneverTheyRun) {
  std::vector<cv::Mat> captures;
  for (int f = 0; f < 3 * kFrames; ++f)
    captures.push_back(capture(f, f >= kFrames && f < kFrames + 4));
  auto whole = stream(true);
  for (int f = 0; f < 3 * kFrames; ++f) whole.consume(matched(f, captures[f]));
  const std::vector<Set> expected = std::move(sets_);
  sets_.clear();

  SteppingClock clock;
  auto sliced = stream(true);
  int frames_left_with_steps = 0;
  for (int f = 0; f < 3 * kFrames; ++f) {
    sliced.accept(matched(f, captures[f]));
    const std::size_t queued = sliced.queuedSteps();
    sliced.runQueued(clock, clock.now() + std::chrono::microseconds(2));
    // One step ran: one fewer queued, or its next steps in its place.
    if (queued > 0) {
      EXPECT_GE(sliced.queuedSteps() + 1, queued) << "frame " << f;
    }
    if (sliced.queuedSteps() > 0) ++frames_left_with_steps;
  }
  EXPECT_LT(sets_.size(), expected.size()) << "the last set's completion waits for its steps";
  EXPECT_GE(frames_left_with_steps, 3 * 3) << "each set's steps spread over several frames";
  sliced.runQueued();
  EXPECT_EQ(sliced.queuedSteps(), 0u);
  ASSERT_EQ(sets_.size(), expected.size());
  for (std::size_t i = 0; i < sets_.size(); ++i) {
    EXPECT_EQ(sets_[i].first, expected[i].first);
    EXPECT_EQ(cv::norm(sets_[i].col, expected[i].col, cv::NORM_INF), 0.0) << "set " << i;
  }
  EXPECT_EQ(sliced.counters().motion_masked, whole.counters().motion_masked);
  EXPECT_EQ(sliced.counters().motion_changes_accepted, whole.counters().motion_changes_accepted);
  EXPECT_EQ(sliced.counters().completed, whole.counters().completed);
}

// Steps never run by the caller: a set is handed on when its pair takes the next set's white.
TEST_F(HiddenMotion, APairsNextSetRunsThePreviousSetsSteps) {
  auto s = stream(true);
  for (int f = 0; f < kFrames; ++f) s.accept(matched(f, capture(f, false)));
  EXPECT_TRUE(sets_.empty());
  EXPECT_GT(s.queuedSteps(), 0u);
  s.accept(matched(kFrames, capture(kFrames, false)));
  ASSERT_EQ(sets_.size(), 1u);
  EXPECT_EQ(sets_[0].first, 0);
  const cv::Rect all(0, 0, cam.width, cam.height);
  EXPECT_GE(rightColumns(sets_[0].col, all), all.area() - 2);
}

}  // namespace
}  // namespace procam::unit
