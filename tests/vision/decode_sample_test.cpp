// The shared real captures (kamino410/procam-calibration sample): the generated patterns match the
// shipped ones byte for byte, integer decoding agrees with OpenCV contrib's GrayCodePattern, and
// sub-pixel decoding fits the chessboard plate better than integer decoding.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light.hpp>

#include "tests/support/test_paths.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> sampleDir() {
  const auto shared = procam::test::sharedDir();
  if (!shared) return std::nullopt;
  // Only an absent sample skips: a sample missing a folder or an image fails the tests.
  const fs::path dir = *shared / "datasets" / "procam-calibration-sample";
  if (!fs::exists(dir)) return std::nullopt;
  return dir;
}

std::vector<cv::Mat> readFolder(const fs::path& dir) {
  auto files = listImages(dir);
  EXPECT_TRUE(files) << (files ? "" : files.error());
  if (!files) return {};
  auto images = readCaptures(*files);
  EXPECT_TRUE(images) << (images ? "" : images.error());
  return images ? *images : std::vector<cv::Mat>{};
}

// The pattern images as shipped: 1024x768, one stripe per pattern pixel, 10 + 10 bits.
CodeSpec patternSpec() {
  return *CodeSpec::make({.proj_width = 1024, .proj_height = 768});
}
// The projector the calibration describes: each stripe two projector pixels wide.
CodeSpec projectorSpec() {
  return *CodeSpec::make({.proj_width = 2048, .proj_height = 1536, .step = 2});
}

// Each pose is read once for all tests (PNG decoding is most of the time).
const std::vector<cv::Mat>& poseCaptures(const fs::path& dir, int index) {
  static std::map<int, std::vector<cv::Mat>> cache;
  auto it = cache.find(index);
  if (it == cache.end())
    it = cache.emplace(index, readFolder(dir / ("capture_" + std::to_string(index)))).first;
  return it->second;
}

DecodeOptions openCvThresholds() {
  DecodeOptions o;
  o.shadow_threshold = 40;
  o.min_margin = 5;
  return o;
}

TEST(Sample, PresetReproducesTheShippedPatternsByteForByte) {
  const auto dir = sampleDir();
  PROCAM_SKIP_WITHOUT(dir, "shared sample data not found");
  const CodeSpec spec = patternSpec();
  auto frames = parseLayout("opencv", spec);
  ASSERT_TRUE(frames) << frames.error();
  const auto generated = renderSequence(spec, *frames);
  ASSERT_EQ(generated.size(), 42u);
  for (std::size_t i = 0; i < generated.size(); ++i) {
    char name[48];
    std::snprintf(name, sizeof name, "pattern_%02zu.png", i);
    const cv::Mat shipped =
        cv::imread((*dir / "graycode_pattern" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(shipped.type(), CV_8UC1) << name;
    ASSERT_EQ(shipped.size(), generated[i].size()) << name;
    EXPECT_EQ(cv::countNonZero(shipped != generated[i]), 0) << name;
  }
  // At projector resolution (step 2) the same sequence is the shipped one scaled up by two.
  const auto wide = renderSequence(projectorSpec(), *parseLayout("opencv", projectorSpec()));
  for (std::size_t i = 0; i < wide.size(); ++i) {
    cv::Mat down;
    cv::resize(wide[i], down, {1024, 768}, 0, 0, cv::INTER_NEAREST);
    EXPECT_EQ(cv::countNonZero(down != generated[i]), 0) << i;
  }
}

// readCaptures decodes the files on several threads: the images and their order must be what one
// thread reads, and progress must count up once per file.
TEST(Sample, ParallelReadingGivesTheSequentialImages) {
  const auto dir = sampleDir();
  PROCAM_SKIP_WITHOUT(dir, "shared sample data not found");
  auto files = listImages(*dir / "capture_2");
  ASSERT_TRUE(files) << files.error();
  auto one = readCaptures(*files, {}, 1);
  ASSERT_TRUE(one) << one.error();
  for (const unsigned threads : {0u, 3u, 8u}) {
    std::vector<std::size_t> seen;
    auto many = readCaptures(
        *files,
        [&](std::size_t done, std::size_t total) {
          EXPECT_EQ(total, files->size());
          seen.push_back(done);
        },
        threads);
    ASSERT_TRUE(many) << many.error();
    ASSERT_EQ(many->size(), one->size());
    for (std::size_t i = 0; i < one->size(); ++i) {
      ASSERT_EQ((*many)[i].type(), (*one)[i].type()) << i;
      ASSERT_EQ((*many)[i].size(), (*one)[i].size()) << i;
      EXPECT_EQ(cv::norm((*many)[i], (*one)[i], cv::NORM_INF), 0.0) << "image " << i;
    }
    ASSERT_EQ(seen.size(), files->size());
    for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i + 1);
  }
  // A damaged file is named whatever the thread count: the first one in order.
  const fs::path broken = fs::temp_directory_path() / ("procam_read_" + std::to_string(::getpid()));
  fs::remove_all(broken);
  fs::create_directories(broken);
  std::vector<fs::path> copies;
  for (std::size_t i = 0; i < 6; ++i) {
    copies.push_back(broken / ("f" + std::to_string(i) + ".png"));
    fs::copy_file((*files)[i], copies.back());
  }
  fs::resize_file(copies[4], 50);
  fs::resize_file(copies[2], 50);
  for (const unsigned threads : {1u, 4u}) {
    auto r = readCaptures(copies, {}, threads);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().find("f2.png"), std::string::npos) << r.error();
  }
  fs::remove_all(broken);
}

// The set with complements read as a plain code through the layout's skip items: the same maps as
// decoding only the pattern and reference frames with a plain layout, batch and streaming alike.
TEST(Sample, SkippedComplementsDecodeAsThePlainCode) {
  const auto dir = sampleDir();
  PROCAM_SKIP_WITHOUT(dir, "shared sample data not found");
  const CodeSpec spec = patternSpec();
  const auto skipping = parseLayout("cols:pairs-skip,rows:pairs-skip,white,black", spec);
  ASSERT_TRUE(skipping) << skipping.error();
  const auto plain = parseLayout("cols:plain,rows:plain,white,black", spec);
  ASSERT_TRUE(plain) << plain.error();
  const auto& captures = poseCaptures(*dir, 3);
  ASSERT_EQ(captures.size(), 42u);
  std::vector<cv::Mat> kept;
  for (std::size_t i = 0; i < captures.size(); ++i)
    if ((*skipping)[i].role != FrameRole::kSkip) kept.push_back(captures[i]);
  ASSERT_EQ(kept.size(), plain->size());
  auto expected = decode(spec, *plain, kept, openCvThresholds());
  ASSERT_TRUE(expected) << expected.error();
  auto skipped = decode(spec, *skipping, captures, openCvThresholds());
  ASSERT_TRUE(skipped) << skipped.error();
  auto stream =
      StreamingDecoder::create(spec, *skipping, captures.front().size(), CV_8U, openCvThresholds());
  ASSERT_TRUE(stream) << stream.error();
  for (std::size_t i = captures.size(); i-- > 0;) ASSERT_TRUE(stream->add(i, captures[i]));
  DecodeResult streamed;
  ASSERT_TRUE(stream->finish(streamed));
  // The threshold decisions find a good part of the plate (and differ from the complement ones).
  EXPECT_GT(expected->validFraction(), 0.05);
  for (const DecodeResult* r : {&*skipped, &streamed}) {
    EXPECT_EQ(cv::norm(r->mask, expected->mask, cv::NORM_INF), 0.0);
    for (const auto& [ours, ref] : {std::pair{&r->col, &expected->col}, {&r->row, &expected->row}})
      EXPECT_EQ(cv::countNonZero((*ours != *ref) & (*ours == *ours)), 0);
  }
}

TEST(Sample, IntegerMapsAgreeWithOpenCvGetProjPixel) {
  const auto dir = sampleDir();
  PROCAM_SKIP_WITHOUT(dir, "shared sample data not found");
  const CodeSpec spec = patternSpec();
  const auto frames = *parseLayout("opencv", spec);
  cv::structured_light::GrayCodePattern::Params params;
  params.width = 1024;
  params.height = 768;
  auto peer = cv::structured_light::GrayCodePattern::create(params);
  peer->setBlackThreshold(40);
  peer->setWhiteThreshold(5);
  for (int pose = 0; pose < 5; ++pose) {
    const auto& captures = poseCaptures(*dir, pose);
    ASSERT_EQ(captures.size(), 42u);
    auto maps = decode(spec, frames, captures, openCvThresholds());
    ASSERT_TRUE(maps) << maps.error();
    const std::vector<cv::Mat> patterns(captures.begin(), captures.begin() + 40);
    const cv::Mat& white = captures[40];
    const cv::Mat& black = captures[41];
    long both = 0, agree = 0, ours_only = 0, peer_only = 0;
    for (int y = 0; y < white.rows; ++y)
      for (int x = 0; x < white.cols; ++x) {
        // OpenCV users mask shadows (|white - black| > blackThreshold) before getProjPixel.
        bool peer_valid =
            std::abs(white.at<std::uint8_t>(y, x) - black.at<std::uint8_t>(y, x)) > 40;
        cv::Point p;
        if (peer_valid) peer_valid = !peer->getProjPixel(patterns, x, y, p);
        const bool ours = maps->mask.at<std::uint8_t>(y, x) != 0;
        ours_only += ours && !peer_valid;
        peer_only += peer_valid && !ours;
        if (!ours || !peer_valid) continue;
        ++both;
        agree += maps->col.at<float>(y, x) == static_cast<float>(p.x) &&
                 maps->row.at<float>(y, x) == static_cast<float>(p.y);
      }
    const double fraction = static_cast<double>(agree) / static_cast<double>(both);
    std::printf("pose %d: %ld valid in both, %.4f%% agree; valid only ours %ld, only OpenCV %ld\n",
                pose, both, 100.0 * fraction, ours_only, peer_only);
    EXPECT_GT(both, 100000) << "pose " << pose;
    // docs/decoding.md publishes exact agreement: every pixel both decode, and the same pixels
    // valid in each (measured: 584,109-735,662 pixels a pose, none valid in one decoder only).
    EXPECT_EQ(agree, both) << "pose " << pose;
    EXPECT_EQ(ours_only, 0) << "pose " << pose;
    EXPECT_EQ(peer_only, 0) << "pose " << pose;
  }
}

struct Calibration {
  cv::Mat cam_int, cam_dist, proj_int, proj_dist;
};

Calibration readCalibration(const fs::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  Calibration c;
  fs["cam_int"] >> c.cam_int;
  fs["cam_dist"] >> c.cam_dist;
  fs["proj_int"] >> c.proj_int;
  fs["proj_dist"] >> c.proj_dist;
  return c;
}

// Pixels inside the chessboard's inner corners (the plate), found in the white frame.
cv::Mat plateMask(const cv::Mat& white) {
  std::vector<cv::Point2f> corners;
  cv::Mat mask = cv::Mat::zeros(white.size(), CV_8U);
  for (const cv::Size board : {cv::Size(9, 7), cv::Size(7, 9)}) {
    if (!cv::findChessboardCorners(white, board, corners)) continue;
    std::vector<cv::Point> hull;
    std::vector<cv::Point> pts(corners.begin(), corners.end());
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(mask, hull, cv::Scalar(255));
    break;
  }
  return mask;
}

double homographyRms(const std::vector<cv::Point2f>& cam, const std::vector<cv::Point2f>& proj) {
  const cv::Mat h = cv::findHomography(cam, proj, 0);
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(cam, mapped, h);
  double sum = 0;
  for (std::size_t i = 0; i < cam.size(); ++i) {
    const cv::Point2f d = mapped[i] - proj[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / static_cast<double>(cam.size()));
}

TEST(Sample, SubpixelFitsThePlateAtLeastTwiceAsWellAsInteger) {
  const auto dir = sampleDir();
  PROCAM_SKIP_WITHOUT(dir, "shared sample data not found");
  const Calibration calib = readCalibration(*dir / "calibration_result.xml");
  ASSERT_FALSE(calib.cam_int.empty());
  const CodeSpec spec = projectorSpec();
  const auto frames = *parseLayout("opencv", spec);
  for (int pose = 0; pose < 5; ++pose) {
    const auto& captures = poseCaptures(*dir, pose);
    ASSERT_EQ(captures.size(), 42u);
    DecodeOptions options = openCvThresholds();
    auto integer = decode(spec, frames, captures, options);
    options.subpixel = true;
    auto subpixel = decode(spec, frames, captures, options);
    ASSERT_TRUE(integer && subpixel);
    const cv::Mat plate = plateMask(captures[40]);
    ASSERT_GT(cv::countNonZero(plate), 10000) << "chessboard not found in pose " << pose;
    std::vector<cv::Point2f> cam, proj_int, proj_sub;
    for (int y = 0; y < plate.rows; ++y)
      for (int x = 0; x < plate.cols; ++x) {
        if (!plate.at<std::uint8_t>(y, x) || !integer->mask.at<std::uint8_t>(y, x)) continue;
        cam.emplace_back(static_cast<float>(x), static_cast<float>(y));
        // The calibration numbered stripe c as projector pixel 2c (its first pixel); our maps give
        // the stripe centre 2c + 0.5.
        proj_int.emplace_back(integer->col.at<float>(y, x) - 0.5f,
                              integer->row.at<float>(y, x) - 0.5f);
        proj_sub.emplace_back(subpixel->col.at<float>(y, x) - 0.5f,
                              subpixel->row.at<float>(y, x) - 0.5f);
      }
    cv::undistortPoints(cam, cam, calib.cam_int, calib.cam_dist, cv::noArray(), calib.cam_int);
    cv::undistortPoints(proj_int, proj_int, calib.proj_int, calib.proj_dist, cv::noArray(),
                        calib.proj_int);
    cv::undistortPoints(proj_sub, proj_sub, calib.proj_int, calib.proj_dist, cv::noArray(),
                        calib.proj_int);
    // Decoding errors (a few pixels on the printed squares' edges) would dominate a plain least
    // squares fit; keep the pixels that a robust fit of the integer map explains.
    std::vector<std::uint8_t> inliers;
    cv::findHomography(cam, proj_int, cv::RANSAC, 4.0, inliers);
    std::vector<cv::Point2f> c2, i2, s2;
    for (std::size_t i = 0; i < cam.size(); ++i)
      if (inliers[i]) c2.push_back(cam[i]), i2.push_back(proj_int[i]), s2.push_back(proj_sub[i]);
    const double rms_int = homographyRms(c2, i2);
    const double rms_sub = homographyRms(c2, s2);
    std::printf(
        "pose %d: %zu plate pixels (%zu inliers), homography residual RMS integer %.3f px, "
        "sub-pixel %.3f px (%.2fx)\n",
        pose, cam.size(), c2.size(), rms_int, rms_sub, rms_int / rms_sub);
    EXPECT_GE(rms_int / rms_sub, 2.0) << "pose " << pose;
    // docs/decoding.md publishes 0.33-0.39 px sub-pixel; held at 1.5x the top of that range.
    EXPECT_LE(rms_sub, 1.5 * 0.39) << "pose " << pose;
  }
}

}  // namespace
}  // namespace procam::vision
