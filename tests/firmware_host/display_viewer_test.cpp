// What the tracked viewer sees in the shipped office (hw/installations/office1998.yaml, unit
// hw/units/default.yaml, its hidden slot plan), from three eye positions along the viewer's walk:
// the pipeline renders for the eye, the frames go to the simulated projectors through
// rendererPlaneWord, and LightTransport::eyeImage integrates the light at the eye over each
// frame. The eye image is normalised per pixel by the eye images of a white and a black desired
// image through the same path (viewer_metrics.hpp) and compared with the desired image in sRGB
// grey levels over the covered display-surface pixels.
//  - two-pass correction: PSNR >= 28 dB; the uncorrected baseline (every projector shows the
//    desired image directly, normalised by its own white field) reported and at least 6 dB worse;
//  - scanning on vs off (code words zeroed, same frame): < 1 grey level anywhere;
//  - blend uniformity over overlaps of the white field as the viewer sees it, against each
//    projector's light alone: bounded, and far from the unblended sum.
// The eye integrates kFrames consecutive frames (the temporal dither is made to be averaged by
// the eye; 2 frames = 33 ms); the eye image is kEye, 320x240 with a 60 degree field (smaller than
// the renderer's 1024x768 default to keep the ray-cast eye within the test's time).
// PROCAM_DISPLAY_DUMP=DIR writes PNGs: viewer vs desired side by side (corrected and uncorrected),
// the overlap map, the blend masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "firmware_host/unit/display_pipeline.hpp"
#include "firmware_host/unit/viewer_metrics.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

constexpr int kFrames = 2;
const cv::Size kEye(320, 240);
constexpr double kFov = 60;
const cv::Vec3d kTarget(1524, 3048, 1200);  // the north wall above the desk and board

std::string dumpDir() {
  const char* d = std::getenv("PROCAM_DISPLAY_DUMP");
  if (d == nullptr || *d == 0) return {};
  std::filesystem::create_directories(d);
  return d;
}

class ViewerWalk : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    render::EglContext* ctx = test::sharedContext(&why);
    if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
    auto office = test::loadOffice();
    ASSERT_TRUE(office) << office.error();
    office_ = std::move(*office);
    DisplayOptions opt;
    opt.eye_size = kEye;
    opt.eye_fov_deg = kFov;
    opt.shading.lit = false;  // a desktop image carries its own shading
    auto d = DisplayPipeline::create(*ctx, office_.calibration, office_.plan, opt);
    ASSERT_TRUE(d) << d.error();
    display_ = std::move(*d);
    ASSERT_TRUE(display_->setSurface(office_.surface));
    picture_ = test::smoothPicture(kEye);
  }

  // The eye image of one frame with the desktop showing `image` (corrected path).
  cv::Mat corrected(const cv::Mat& image, const Gaze& gaze, std::int64_t f, cv::Mat* desired) {
    EXPECT_TRUE(display_->setDesktop(image, 2000));
    auto frame = display_->renderFrame(gaze, f);
    EXPECT_TRUE(frame) << frame.error();
    if (!frame) return {};
    if (desired) *desired = frame->desired;
    auto eye = viewFrame(*office_.light, frame->packed, simEye(frame->view), f);
    EXPECT_TRUE(eye) << eye.error();
    return eye ? *eye : cv::Mat();
  }
  // The eye image with given drive images packed on the CPU (baselines, single projectors).
  cv::Mat direct(const std::vector<cv::Mat>& drive, const Gaze& gaze, std::int64_t f) {
    auto packed = display_->packDrive(drive, f);
    EXPECT_TRUE(packed) << packed.error();
    if (!packed) return {};
    auto eye = viewFrame(*office_.light, *packed, simEye(display_->eyeView(gaze, f)), f);
    EXPECT_TRUE(eye) << eye.error();
    return eye ? *eye : cv::Mat();
  }
  std::vector<cv::Mat> uniformDrive(int level) const {
    std::vector<cv::Mat> d;
    for (int j = 0; j < display_->projectorCount(); ++j)
      d.emplace_back(display_->projectorSize(j), CV_8UC3, cv::Scalar::all(level));
    return d;
  }

  test::Office office_;
  std::unique_ptr<DisplayPipeline> display_;
  cv::Mat picture_;
};

TEST_F(ViewerWalk, CorrectedBeatsUncorrectedScanningIsInvisibleBlendIsUniform) {
  const std::string dump = dumpDir();
  const cv::Mat white(kEye, CV_8UC3, cv::Scalar::all(255));
  const std::vector<cv::Mat> black_drive = uniformDrive(0), white_drive = uniformDrive(255);
  int position = 0;
  for (double t_s : {0.5, 2.5, 4.5}) {
    const auto t = sched::atNanos(static_cast<std::int64_t>(t_s * 1e9));
    const auto head = office_.world->viewerEye(t);
    ASSERT_TRUE(head) << "the office has no viewer path";
    const Gaze gaze{*head, kTarget};
    const std::int64_t f0 = office_.world->clock().frameAt(t);
    cv::Mat desired, content, white_field, black_field, unc, unc_white;
    std::vector<cv::Mat> uncorrected_drive;
    const auto add = [](cv::Mat& sum, const cv::Mat& img) {
      sum = sum.empty() ? img.clone() : cv::Mat(sum + img);
    };
    for (int k = 0; k < kFrames; ++k) {
      const std::int64_t f = f0 + k;
      const cv::Mat c = corrected(picture_, gaze, f, &desired);
      const cv::Mat w = corrected(white, gaze, f, nullptr);
      // Black drive has no display plane lit whatever the blend: the CPU packing of all-zero
      // drive images is the corrected black frame exactly (same pattern planes).
      const cv::Mat b = direct(black_drive, gaze, f);
      ASSERT_FALSE(c.empty() || w.empty() || b.empty());
      if (uncorrected_drive.empty())
        for (int j = 0; j < display_->projectorCount(); ++j)
          uncorrected_drive.push_back(srgbToDrive(desired, display_->projectorSize(j)));
      const cv::Mat u = direct(uncorrected_drive, gaze, f);
      const cv::Mat uw = direct(white_drive, gaze, f);
      ASSERT_FALSE(u.empty() || uw.empty());
      add(content, c), add(white_field, w), add(black_field, b), add(unc, u), add(unc_white, uw);
    }
    content /= kFrames, white_field /= kFrames, black_field /= kFrames, unc /= kFrames;
    unc_white /= kFrames;
    const cv::Mat surface =
        displaySurfacePixels(*office_.world, simEye(display_->eyeView(gaze, f0)));
    const cv::Mat mask = coveredPixels(white_field, black_field, {}, surface);
    const cv::Mat want = greyLevels(desiredLinear(desired));
    const cv::Mat seen = greyLevels(viewerLinear(content, white_field, black_field));
    const cv::Mat seen_unc = greyLevels(viewerLinear(unc, unc_white, black_field));
    const PsnrFigures good = psnr(seen, want, mask);
    const PsnrFigures bad = psnr(seen_unc, want, mask);

    // Scanning on vs off in a frame where the north wall's projector (the wall the viewer
    // faces) shows a pattern pair: the same frame twice, code words zeroed the second time.
    std::int64_t fs = f0;
    while (!std::any_of(office_.plan.frame(fs).projectors[0].begin(),
                        office_.plan.frame(fs).projectors[0].end(),
                        [](const sched::Slot& s) { return s.role == sched::SlotRole::Pattern; }))
      ++fs;
    const cv::Mat on_img = corrected(picture_, gaze, fs, nullptr);
    display_->setScanning(false);
    const cv::Mat off_img = corrected(picture_, gaze, fs, nullptr);
    display_->setScanning(true);
    ASSERT_FALSE(on_img.empty() || off_img.empty());
    const cv::Mat on = greyLevels(viewerLinear(on_img, white_field, black_field));
    const cv::Mat off = greyLevels(viewerLinear(off_img, white_field, black_field));
    const GreyDifference scan = greyDifference(on, off, mask);
    std::printf(
        "eye %d at (%.0f, %.0f, %.0f) frames %lld..%lld: covered %zu of %d px; corrected PSNR "
        "%.2f dB (rms %.2f levels), uncorrected %.2f dB (rms %.2f); scanning on/off (frame %lld) "
        "max %.5f mean %.6f levels\n",
        position, (*head)[0], (*head)[1], (*head)[2], static_cast<long long>(f0),
        static_cast<long long>(f0 + kFrames - 1), good.pixels, kEye.area(), good.psnr_db,
        good.rms_levels, bad.psnr_db, bad.rms_levels, static_cast<long long>(fs), scan.max_levels,
        scan.mean_levels);
    EXPECT_GT(good.pixels, static_cast<std::size_t>(kEye.area() / 4)) << "too little is covered";
    EXPECT_GE(good.psnr_db, 28.0) << "eye " << position;
    EXPECT_LE(bad.psnr_db, good.psnr_db - 6.0) << "eye " << position;
    EXPECT_LT(scan.max_levels, 1.0) << "eye " << position;
    if (!dump.empty()) {
      const std::string base = dump + "/viewer" + std::to_string(position);
      cv::imwrite(base + "_corrected_vs_desired.png", sideBySide(seen, want, mask));
      cv::imwrite(base + "_uncorrected_vs_desired.png", sideBySide(seen_unc, want, mask));
    }

    // Blend uniformity from the middle of the walk: each projector alone at full white.
    if (position == 1) {
      std::vector<cv::Mat> singles;
      for (int j = 0; j < display_->projectorCount(); ++j) {
        std::vector<cv::Mat> drive = black_drive;
        drive[static_cast<std::size_t>(j)] = white_drive[static_cast<std::size_t>(j)];
        singles.push_back(direct(drive, gaze, f0));
        ASSERT_FALSE(singles.back().empty());
      }
      const cv::Mat black0 = direct(black_drive, gaze, f0);
      const cv::Mat unblended = direct(white_drive, gaze, f0);
      const BlendUniformity u = blendUniformity(white_field, black0, singles, mask);
      const BlendUniformity none = blendUniformity(unblended, black0, singles, mask);
      std::printf(
          "blend: %zu single, %zu overlap px; single mean %.3f; overlap mean %.3f p05 %.3f p95 "
          "%.3f, within 10%% %.1f %%, within [min, max] %.1f %%; unblended overlap mean %.3f\n",
          u.single_pixels, u.overlap_pixels, u.single_mean, u.overlap_mean, u.overlap_p05,
          u.overlap_p95, 100 * u.overlap_within_10pct, 100 * u.overlap_within_bounds,
          none.overlap_mean);
      EXPECT_GT(u.overlap_pixels, 1000u) << "the walk's middle view should include overlaps";
      EXPECT_NEAR(u.single_mean, 1.0, 0.05);
      EXPECT_NEAR(u.overlap_mean, 1.0, 0.1);
      EXPECT_GE(u.overlap_p05, 0.7);
      EXPECT_LE(u.overlap_p95, 1.3);
      EXPECT_GE(u.overlap_within_bounds, 0.95);
      EXPECT_GT(none.overlap_mean, 1.7);  // unblended, an overlap is the sum of its projectors
      if (!dump.empty()) {
        cv::imwrite(dump + "/blend_overlaps.png", overlapMap(black0, singles));
        for (int j = 0; j < display_->projectorCount(); ++j)
          cv::imwrite(dump + "/blend_mask" + std::to_string(j) + ".png",
                      display_->renderer().blendMask16(display_->rendererIndex(j)));
      }
    }
    ++position;
  }
}

}  // namespace
}  // namespace procam::unit
