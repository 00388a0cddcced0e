// Synthetic captures: the projected sequence seen by a camera through a homography, with blur,
// gamma, ambient light, albedo variation and noise. Ground truth is the homography itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::vision {
namespace {

struct Scene {
  cv::Size camera{640, 480};
  cv::Matx33d cam_to_proj;  // camera pixel -> projector pixel
  cv::Mat albedo;           // CV_32F, 0..1
  double ambient = 0.08;    // fraction of full scale
  double gamma = 1.0 / 2.2;
  double blur_sigma = 0.7;  // camera pixels
  double noise = 1.5;       // 8-bit levels
  int depth = CV_8U;
};

Scene makeScene(const CodeSpec& spec, cv::Size camera = {640, 480}) {
  Scene s;
  s.camera = camera;
  // A tilted plane filling most of the view: perspective and rotation; each stripe spans about
  // 1.6 camera pixels for the sizes used here (as in the shared sample).
  const cv::Size proj = spec.projectorSize();
  const float w = static_cast<float>(camera.width) / 640.0f;
  const float h = static_cast<float>(camera.height) / 480.0f;
  std::vector<cv::Point2f> cam = {
      {20 * w, 30 * h}, {620 * w, 10 * h}, {630 * w, 470 * h}, {10 * w, 450 * h}};
  std::vector<cv::Point2f> prj = {{0.02f * proj.width, 0.05f * proj.height},
                                  {0.97f * proj.width, 0.0f},
                                  {0.93f * proj.width, 0.98f * proj.height},
                                  {0.0f, 0.92f * proj.height}};
  s.cam_to_proj = cv::Matx33d(cv::getPerspectiveTransform(cam, prj));
  s.albedo.create(s.camera, CV_32F);
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x)
      s.albedo.at<float>(y, x) =
          static_cast<float>(0.55 + 0.35 * std::sin(x * 0.021) * std::cos(y * 0.017 + 0.4));
  return s;
}

// Renders projector images into the camera: 3x3 supersampling of the sharp projected image
// (the camera integrates over its pixel), then optics and sensor.
std::vector<cv::Mat> capture(const Scene& s, const std::vector<cv::Mat>& projected, unsigned seed) {
  constexpr int kSuper = 3;
  // Supersampled camera pixel (X, Y) is at camera ((X + 0.5) / 3 - 0.5, ...).
  const cv::Matx33d to_cam(1.0 / kSuper, 0, 0.5 / kSuper - 0.5, 0, 1.0 / kSuper, 0.5 / kSuper - 0.5,
                           0, 0, 1);
  const cv::Matx33d super_to_proj = s.cam_to_proj * to_cam;
  std::mt19937 rng(seed);
  std::vector<cv::Mat> out;
  for (const cv::Mat& p : projected) {
    cv::Mat big, small;
    cv::warpPerspective(p, big, cv::Mat(super_to_proj), s.camera * kSuper,
                        cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
    big.convertTo(big, CV_32F, 1.0 / 255.0);
    cv::resize(big, small, s.camera, 0, 0, cv::INTER_AREA);
    cv::GaussianBlur(small, small, {0, 0}, s.blur_sigma);
    cv::Mat light = s.albedo.mul(small * (1.0 - s.ambient) + s.ambient);
    cv::pow(light, s.gamma, light);
    cv::Mat noise(s.camera, CV_32F);
    // Seeded before each frame's draw, so a capture's noise is the seed's alone (it was drawn
    // from whatever OpenCV's generator held after the previous test, so a figure depended on
    // which tests ran before).
    cv::theRNG().state = rng();
    cv::randn(noise, 0.0, s.noise / 255.0);
    light += noise;
    cv::Mat img;
    if (s.depth == CV_8U) {
      light.convertTo(img, CV_8U, 255.0);
    } else {
      light.convertTo(img, CV_16U, 65535.0);
    }
    out.push_back(img);
  }
  return out;
}

struct Truth {
  cv::Point2d at;      // projector coordinate of the pixel centre
  cv::Point2d lo, hi;  // bounding box of the pixel's footprint
};

Truth truthAt(const Scene& s, int x, int y) {
  auto map = [&](double u, double v) {
    const cv::Vec3d q = s.cam_to_proj * cv::Vec3d(u, v, 1);
    return cv::Point2d(q[0] / q[2], q[1] / q[2]);
  };
  Truth t{map(x, y), {1e9, 1e9}, {-1e9, -1e9}};
  for (const double dx : {-0.5, 0.5})
    for (const double dy : {-0.5, 0.5}) {
      const cv::Point2d c = map(x + dx, y + dy);
      t.lo = {std::min(t.lo.x, c.x), std::min(t.lo.y, c.y)};
      t.hi = {std::max(t.hi.x, c.x), std::max(t.hi.y, c.y)};
    }
  return t;
}

// Stripe of a continuous projector coordinate (projector pixel centres at integers).
long stripeOf(const AxisCode& a, double coordinate) {
  return static_cast<long>(a.codeAt(static_cast<int>(std::floor(coordinate + 0.5))));
}

struct Score {
  long lit = 0, exact = 0, off_by_more = 0, valid = 0;
  double err_int = 0, err_sub = 0;
  long n_err = 0;
};

Score score(const CodeSpec& spec, const Scene& s, const DecodeResult& r,
            const DecodeResult* subpixel, const std::vector<cv::Mat>& caps, int white, int black) {
  Score sc;
  const AxisCode& ac = spec.axis(Axis::kCols);
  const AxisCode& ar = spec.axis(Axis::kRows);
  const double full = s.depth == CV_8U ? 255.0 : 65535.0;
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      const Truth t = truthAt(s, x, y);
      const bool inside =
          t.lo.x > 1 && t.lo.y > 1 && t.hi.x < ac.extent - 2 && t.hi.y < ar.extent - 2;
      const double range =
          (caps[static_cast<std::size_t>(white)].depth() == CV_8U
               ? caps[static_cast<std::size_t>(white)].at<std::uint8_t>(y, x) -
                     caps[static_cast<std::size_t>(black)].at<std::uint8_t>(y, x)
               : caps[static_cast<std::size_t>(white)].at<std::uint16_t>(y, x) -
                     caps[static_cast<std::size_t>(black)].at<std::uint16_t>(y, x)) /
          full;
      const bool well_lit = inside && range > 0.25;
      const bool valid = r.mask.at<std::uint8_t>(y, x) != 0;
      if (!valid && !well_lit) continue;
      if (valid) {
        ++sc.valid;
        const double cx = ac.codeOf(r.col.at<float>(y, x));
        const double cy = ar.codeOf(r.row.at<float>(y, x));
        if (inside &&
            (std::abs(cx - stripeOf(ac, t.at.x)) > 1 || std::abs(cy - stripeOf(ar, t.at.y)) > 1))
          ++sc.off_by_more;
      }
      if (!well_lit) continue;
      ++sc.lit;
      if (!valid) continue;
      const double cx = ac.codeOf(r.col.at<float>(y, x));
      const double cy = ar.codeOf(r.row.at<float>(y, x));
      sc.exact += cx >= stripeOf(ac, t.lo.x) && cx <= stripeOf(ac, t.hi.x) &&
                  cy >= stripeOf(ar, t.lo.y) && cy <= stripeOf(ar, t.hi.y);
      if (subpixel) {
        const double ex = r.col.at<float>(y, x) - t.at.x, ey = r.row.at<float>(y, x) - t.at.y;
        const double sx = subpixel->col.at<float>(y, x) - t.at.x;
        const double sy = subpixel->row.at<float>(y, x) - t.at.y;
        sc.err_int += ex * ex + ey * ey;
        sc.err_sub += sx * sx + sy * sy;
        ++sc.n_err;
      }
    }
  return sc;
}

struct Case {
  const char* name;
  int proj_w, proj_h, step;
  CodeFamily family;
  bool centred;
  const char* layout;
  int depth;
  // docs/decoding.md's error RMS on this scene (projector px), integer and sub-pixel: fixed
  // seeds make every run measure the same; each is held at 1.5 times.
  double rms_integer, rms_subpixel;
};

class SyntheticTest : public testing::TestWithParam<Case> {};

TEST_P(SyntheticTest, WellLitPixelsDecodeExactly) {
  const Case& c = GetParam();
  const CodeSpec spec = *CodeSpec::make({.proj_width = c.proj_w,
                                         .proj_height = c.proj_h,
                                         .family = c.family,
                                         .step = c.step,
                                         .centred = c.centred});
  const auto frames = parseLayout(c.layout, spec);
  ASSERT_TRUE(frames) << frames.error();
  Scene scene = makeScene(spec);
  scene.depth = c.depth;
  const auto caps = capture(scene, renderSequence(spec, *frames), 7);
  const int white = static_cast<int>(
      std::find(frames->begin(), frames->end(), FrameTag{FrameRole::kWhite, Axis::kCols, 0}) -
      frames->begin());
  const int black = static_cast<int>(
      std::find(frames->begin(), frames->end(), FrameTag{FrameRole::kBlack, Axis::kCols, 0}) -
      frames->begin());
  // Every bit decided however small its margin: each well-lit pixel gets a code, and a pixel
  // that straddles a stripe boundary may take either stripe.
  DecodeOptions all;
  all.min_margin = 0;
  if (c.depth == CV_16U) all.shadow_threshold *= 257;
  auto integer = decode(spec, *frames, caps, all);
  ASSERT_TRUE(integer) << integer.error();
  all.subpixel = true;
  auto sub = decode(spec, *frames, caps, all);
  ASSERT_TRUE(sub) << sub.error();
  const Score sc = score(spec, scene, *integer, &*sub, caps, white, black);
  const double exact = static_cast<double>(sc.exact) / static_cast<double>(sc.lit);
  const double rms_int = std::sqrt(sc.err_int / static_cast<double>(sc.n_err));
  const double rms_sub = std::sqrt(sc.err_sub / static_cast<double>(sc.n_err));
  std::printf(
      "%s: %ld well lit, %.3f%% exact, %ld valid, %ld off by more than one stripe; "
      "error RMS integer %.4f px, sub-pixel %.4f px\n",
      c.name, sc.lit, 100.0 * exact, sc.valid, sc.off_by_more, rms_int, rms_sub);
  EXPECT_GT(sc.lit, 150000);
  EXPECT_GE(exact, 0.999);
  EXPECT_EQ(sc.off_by_more, 0);
  EXPECT_LT(rms_sub, 0.5 * rms_int);
  EXPECT_LE(rms_int, 1.5 * c.rms_integer);
  EXPECT_LE(rms_sub, 1.5 * c.rms_subpixel);

  // With the default margins the unconfident boundary pixels are dropped instead, and no
  // valid pixel is off by more than one stripe.
  DecodeOptions defaults;
  if (c.depth == CV_16U) defaults.shadow_threshold *= 257, defaults.min_margin *= 257;
  auto strict = decode(spec, *frames, caps, defaults);
  ASSERT_TRUE(strict) << strict.error();
  const Score st = score(spec, scene, *strict, nullptr, caps, white, black);
  std::printf(
      "%s, default margins: %.3f%% of well-lit pixels valid and exact, %ld valid, "
      "%ld off by more than one stripe\n",
      c.name, 100.0 * static_cast<double>(st.exact) / static_cast<double>(st.lit), st.valid,
      st.off_by_more);
  EXPECT_EQ(st.off_by_more, 0);
  EXPECT_GT(static_cast<double>(st.exact) / static_cast<double>(st.lit), 0.97);
}

INSTANTIATE_TEST_SUITE_P(Scenes, SyntheticTest,
                         testing::Values(Case{"gray_pairs", 400, 300, 1, CodeFamily::kGray, false,
                                              "opencv", CV_8U, 0.41, 0.048},
                                         Case{"gray_step2_centred", 800, 600, 2, CodeFamily::kGray,
                                              true, "refs-pairs", CV_8U, 0.82, 0.096},
                                         Case{"gray_threshold", 400, 300, 1, CodeFamily::kGray,
                                              false, "refs-plain", CV_8U, 0.50, 0.134},
                                         Case{"gray_16bit", 400, 300, 1, CodeFamily::kGray, false,
                                              "opencv", CV_16U, 0.41, 0.048}),
                         [](const auto& p) { return std::string(p.param.name); });

bool sameMaps(const DecodeResult& a, const DecodeResult& b) {
  auto same = [](const cv::Mat& x, const cv::Mat& y) {
    if (x.empty() || y.empty()) return x.empty() && y.empty();
    return x.size() == y.size() && x.type() == y.type() &&
           std::memcmp(x.data, y.data, x.total() * x.elemSize()) == 0;  // NaN == NaN bitwise
  };
  return same(a.col, b.col) && same(a.row, b.row) && same(a.mask, b.mask) &&
         same(a.confidence, b.confidence);
}

struct StreamCase {
  const char* name;
  const char* layout;
  BitDecision decision;
  int depth;
  bool subpixel;
};

class StreamingTest : public testing::TestWithParam<StreamCase> {};

TEST_P(StreamingTest, AnyOrderGivesTheBatchResultAndReusesBuffers) {
  const StreamCase& c = GetParam();
  const CodeSpec spec = *CodeSpec::make({.proj_width = 200, .proj_height = 150});
  const auto frames = *parseLayout(c.layout, spec);
  Scene scene = makeScene(spec, {320, 240});
  scene.depth = c.depth;
  const auto caps = capture(scene, renderSequence(spec, frames), 11);
  DecodeOptions options;
  options.decision = c.decision;
  options.subpixel = c.subpixel;
  auto batch = decode(spec, frames, caps, options);
  ASSERT_TRUE(batch) << batch.error();
  EXPECT_GT(batch->validFraction(), 0.5);

  auto dec = StreamingDecoder::create(spec, frames, scene.camera, c.depth, options);
  ASSERT_TRUE(dec) << dec.error();
  std::vector<std::size_t> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  DecodeResult streamed;
  std::mt19937 rng(3);
  for (int set = 0; set < 3; ++set) {
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t k = 0; k < order.size(); ++k) {
      EXPECT_FALSE(dec->complete());
      ASSERT_TRUE(dec->add(frames[order[k]], caps[order[k]]));
    }
    EXPECT_TRUE(dec->complete());
    const void* col_before = streamed.col.data;
    ASSERT_TRUE(dec->finish(streamed));
    if (set > 0) {
      EXPECT_EQ(streamed.col.data, col_before) << "result buffers reallocated";
    }
    EXPECT_TRUE(sameMaps(streamed, *batch)) << "set " << set;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Decisions, StreamingTest,
    testing::Values(
        StreamCase{"complement", "opencv", BitDecision::kAuto, CV_8U, false},
        StreamCase{"threshold", "refs-plain", BitDecision::kAuto, CV_8U, false},
        StreamCase{"both", "refs-pairs", BitDecision::kBoth, CV_8U, false},
        StreamCase{"forced_threshold", "opencv", BitDecision::kThreshold, CV_16U, false},
        StreamCase{"complement_16bit_subpixel", "opencv", BitDecision::kAuto, CV_16U, true},
        StreamCase{"no_references", "cols,rows", BitDecision::kAuto, CV_8U, true}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(Streaming, RefusesRepeatsStrangersAndIncompleteSets) {
  const CodeSpec spec = *CodeSpec::make({.proj_width = 64, .proj_height = 32});
  const auto frames = *parseLayout("opencv", spec);
  auto dec = StreamingDecoder::create(spec, frames, {40, 30}, CV_8U, {});
  ASSERT_TRUE(dec);
  const cv::Mat img(30, 40, CV_8U, cv::Scalar(9));
  ASSERT_TRUE(dec->add(0, img));
  auto twice = dec->add(0, img);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().find("twice"), std::string::npos);
  EXPECT_FALSE(dec->add(frames.size(), img));
  EXPECT_FALSE(dec->add(1, cv::Mat(30, 41, CV_8U)));
  EXPECT_FALSE(dec->add(1, cv::Mat(30, 40, CV_16U)));
  EXPECT_FALSE(dec->add(1, cv::Mat(30, 40, CV_8UC3)));
  EXPECT_FALSE(dec->add(FrameTag{FrameRole::kPattern, Axis::kRows, 12}, img));
  DecodeResult r;
  auto incomplete = dec->finish(r);
  ASSERT_FALSE(incomplete);
  EXPECT_NE(incomplete.error().find("missing"), std::string::npos);
  EXPECT_NE(incomplete.error().find("col5~"), std::string::npos) << incomplete.error();
  EXPECT_FALSE(StreamingDecoder::create(spec, frames, {40, 30}, CV_32F, {}));
  EXPECT_FALSE(StreamingDecoder::create(spec, frames, {0, 30}, CV_8U, {}));
  DecodeOptions need_refs;
  need_refs.decision = BitDecision::kThreshold;
  EXPECT_FALSE(
      StreamingDecoder::create(spec, *parseLayout("cols,rows", spec), {40, 30}, CV_8U, need_refs));
}

}  // namespace
}  // namespace procam::vision
