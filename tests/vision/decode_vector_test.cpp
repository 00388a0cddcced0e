// The vectorised 8-bit decoder (decode_simd.hpp: the fused batch path and the streaming kernels)
// against a per-pixel reference written from the rules in docs/decoding.md, on captures whose
// true stripe is known: widths that are not a multiple of the 16-pixel vector (the last vector
// overlaps), narrower than a vector (the plain kernels then), captures that are views into
// larger images, both code families, stripes wider than a pixel, and codes whose words do not
// all name a stripe (the range check).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "vision/decoder.hpp"
#include "vision/gray_code.hpp"

namespace procam::vision {
namespace {

struct Case {
  const char* name;
  int width, height;
  CodeParams code;
  const char* layout;
  bool views;  // captures are ROIs of larger images (rows not contiguous)
};

// Captures of a known stripe per pixel: pattern and complement levels with a margin drawn from
// 0..40 (so some bits are unconfident), white/black with some shadowed pixels, and a few pixels
// of pure noise.
struct Scene {
  std::vector<cv::Mat> captures;
  cv::Mat truth_col, truth_row;  // CV_32S stripe values
  cv::Mat noise;                 // CV_8U, 1 where the pixel is pure noise (no true stripe)
};

Scene makeScene(const CodeSpec& spec, const std::vector<FrameTag>& frames, const Case& c) {
  std::mt19937 rng(17);
  Scene s;
  s.truth_col.create(c.height, c.width, CV_32S);
  s.truth_row.create(c.height, c.width, CV_32S);
  s.noise.create(c.height, c.width, CV_8U);
  std::vector<cv::Mat> full;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    cv::Mat m(c.height + 3, c.width + 7, CV_8U, cv::Scalar(0));
    full.push_back(m);
    s.captures.push_back(c.views ? m(cv::Rect(5, 2, c.width, c.height))
                                 : m(cv::Rect(0, 0, c.width, c.height)).clone());
  }
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      std::uint32_t value[kAxisCount] = {};
      for (const Axis axis : {Axis::kCols, Axis::kRows}) {
        const AxisCode& a = spec.axis(axis);
        if (!a.present) continue;
        // Mostly stripes on the projector, sometimes any word of the code's bits.
        value[static_cast<int>(axis)] =
            pick(0, 9) == 0 ? static_cast<std::uint32_t>(pick(0, (1 << a.bits) - 1))
                            : static_cast<std::uint32_t>(pick(static_cast<int>(a.first_code),
                                                              static_cast<int>(a.last_code)));
      }
      s.truth_col.at<std::int32_t>(y, x) = static_cast<std::int32_t>(value[0]);
      s.truth_row.at<std::int32_t>(y, x) = static_cast<std::int32_t>(value[1]);
      const int black = pick(0, 60);
      const int white =
          pick(0, 4) == 0 ? black + pick(0, 50) : std::min(255, black + pick(60, 200));
      const bool noise = pick(0, 49) == 0;
      s.noise.at<std::uint8_t>(y, x) = noise;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const FrameTag& f = frames[i];
        int level = 0;
        if (noise) {
          level = pick(0, 255);
        } else if (f.role == FrameRole::kWhite) {
          level = white;
        } else if (f.role == FrameRole::kBlack) {
          level = black;
        } else {
          const std::uint32_t v = value[static_cast<int>(f.axis)];
          const std::uint32_t word = spec.family() == CodeFamily::kGray ? toGray(v) : v;
          const bool lit = ((word >> f.bit) & 1u) != (f.role == FrameRole::kComplement);
          const int mid = (white + black) / 2, half = pick(0, 20);
          level = std::clamp(lit ? mid + half : mid - half, 0, 255);
        }
        s.captures[i].at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(level);
      }
    }
  return s;
}

// The documented rules, one pixel at a time: bit = pattern > complement, margin = smallest
// |pattern - complement|, valid when white - black > 40, every margin >= 5 and the value names
// a stripe; confidence = min(margin, range) / range.
struct Expected {
  bool valid;
  float col, row, confidence;
};

Expected reference(const CodeSpec& spec, const std::vector<FrameTag>& frames,
                   const std::vector<cv::Mat>& caps, int x, int y) {
  int white = -1, black = -1;
  std::uint32_t word[kAxisCount] = {};
  int margin = 255;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameTag& f = frames[i];
    const int v = caps[i].at<std::uint8_t>(y, x);
    if (f.role == FrameRole::kWhite) white = v;
    if (f.role == FrameRole::kBlack) black = v;
    if (f.role != FrameRole::kPattern) continue;
    for (std::size_t j = 0; j < frames.size(); ++j)
      if (frames[j].role == FrameRole::kComplement && frames[j].axis == f.axis &&
          frames[j].bit == f.bit) {
        const int cv = caps[j].at<std::uint8_t>(y, x);
        margin = std::min(margin, std::abs(v - cv));
        if (v > cv) word[static_cast<int>(f.axis)] |= 1u << f.bit;
      }
  }
  const int range = std::max(white - black, 0);
  bool valid = range > 40 && margin >= 5;
  float coord[kAxisCount] = {};
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const AxisCode& a = spec.axis(axis);
    if (!a.present) continue;
    const std::uint32_t w = word[static_cast<int>(axis)];
    const std::uint32_t value = spec.family() == CodeFamily::kGray ? fromGray(w) : w;
    valid = valid && value >= a.first_code && value <= a.last_code;
    coord[static_cast<int>(axis)] = static_cast<float>(a.centreOf(value));
  }
  const float conf =
      range == 0 ? 0.0f : static_cast<float>(std::min(margin, range)) / static_cast<float>(range);
  return {valid, coord[0], coord[1], conf};
}

// Compares a result with the reference and the truth; returns the number of valid pixels.
int check(const CodeSpec& spec, const std::vector<FrameTag>& frames, const Scene& s,
          const DecodeResult& r, const std::string& what) {
  int valid = 0, mismatches = 0;
  for (int y = 0; y < s.captures[0].rows; ++y)
    for (int x = 0; x < s.captures[0].cols; ++x) {
      const Expected e = reference(spec, frames, s.captures, x, y);
      const bool got = r.mask.at<std::uint8_t>(y, x) == 255;
      const int m = r.mask.at<std::uint8_t>(y, x);
      bool ok = got == e.valid && (m == 0 || m == 255) &&
                std::abs(r.confidence.at<float>(y, x) - e.confidence) <= 1e-6f;
      const cv::Mat* maps[kAxisCount] = {&r.col, &r.row};
      const cv::Mat* truth[kAxisCount] = {&s.truth_col, &s.truth_row};
      for (const Axis axis : {Axis::kCols, Axis::kRows}) {
        const int a = static_cast<int>(axis);
        if (!spec.axis(axis).present) continue;
        const float v = maps[a]->at<float>(y, x);
        if (e.valid) {
          const float want = a == 0 ? e.col : e.row;
          ok = ok && v == want;
          // A valid pixel whose every bit had a margin >= 5 decodes to its true stripe.
          if (!s.noise.at<std::uint8_t>(y, x))
            ok = ok && v == static_cast<float>(
                                spec.axis(axis).centreOf(truth[a]->at<std::int32_t>(y, x)));
        } else {
          ok = ok && std::isnan(v);
        }
      }
      valid += e.valid;
      if (!ok && ++mismatches <= 3)
        ADD_FAILURE() << what << ": pixel (" << x << ", " << y << ") differs from the reference";
    }
  EXPECT_EQ(mismatches, 0) << what;
  return valid;
}

class VectorDecodeTest : public testing::TestWithParam<Case> {};

TEST_P(VectorDecodeTest, BatchAndStreamingMatchTheReferenceAndTheTruth) {
  const Case& c = GetParam();
  const auto spec = CodeSpec::make(c.code);
  ASSERT_TRUE(spec) << spec.error();
  const auto frames = parseLayout(c.layout, *spec);
  ASSERT_TRUE(frames) << frames.error();
  const Scene s = makeScene(*spec, *frames, c);

  auto batch = decode(*spec, *frames, s.captures, {});
  ASSERT_TRUE(batch) << batch.error();
  const int valid = check(*spec, *frames, s, *batch, "batch");
  // The scene makes most pixels decodable and some not: both outcomes are exercised.
  const int pixels = c.width * c.height;
  EXPECT_GT(valid, pixels / 4);
  EXPECT_LT(valid, pixels);

  auto dec = StreamingDecoder::create(*spec, *frames, {c.width, c.height}, CV_8U, {});
  ASSERT_TRUE(dec) << dec.error();
  for (std::size_t i = frames->size(); i-- > 0;) ASSERT_TRUE(dec->add(i, s.captures[i]));
  DecodeResult streamed;
  ASSERT_TRUE(dec->finish(streamed));
  check(*spec, *frames, s, streamed, "streaming");
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, VectorDecodeTest,
    testing::Values(
        // 1024x768: 10 + 10 bits, rows 768..1023 name no stripe (range check).
        Case{"one_vector", 16, 9, {.proj_width = 1024, .proj_height = 768}, "opencv", false},
        Case{"overlapping_tail", 45, 13, {.proj_width = 1024, .proj_height = 768}, "opencv", false},
        Case{"views", 37, 11, {.proj_width = 1024, .proj_height = 768}, "refs-pairs", true},
        Case{"narrower_than_a_vector",
             9,
             20,
             {.proj_width = 1024, .proj_height = 768},
             "opencv",
             false},
        Case{"binary_step3_centred",
             83,
             17,
             {.proj_width = 800,
              .proj_height = 600,
              .family = CodeFamily::kBinary,
              .step = 3,
              .centred = true},
             "opencv",
             false},
        Case{"sixteen_bits_cols_only",
             50,
             8,
             {.proj_width = 40000, .proj_height = 8, .rows = false},
             "opencv",
             false},
        Case{"wide_row", 1283, 3, {.proj_width = 1280, .proj_height = 1024}, "opencv", false}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace procam::vision
