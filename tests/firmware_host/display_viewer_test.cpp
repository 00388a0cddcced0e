// What the tracked viewer sees in the shipped office (hw/installations/office1998.yaml, unit
// hw/units/default.yaml, its hidden slot plan), from three eye positions along the viewer's walk,
// measured by the run stage's own ViewerProbe (firmware_host/sim_job/viewer_probe.hpp): the
// pipeline draws for the eye, the frames are packed for the simulated projectors, and the eye image
// integrates the light at the eye over each frame. The eye image is normalised per pixel by the
// eye images of a white and a black desired image through the same path (viewer_metrics.hpp) and
// compared with the desired image in sRGB grey levels over the covered display-surface pixels.
//  - two-pass correction: PSNR within 3.5 dB of docs/display_runtime.md's; the uncorrected
//    baseline (every projector shows the desired image directly, normalised by its own white
//    field) within 3.5 dB of its published figure either way and at least 6 dB worse;
//  - scanning on vs off (code words zeroed, same frame): within 1.5x the published difference;
//  - blend uniformity over overlaps of the white field as the viewer sees it, against each
//    projector's light alone: bounded, and far from the unblended sum.
// The eye integrates kFrames consecutive frames (the temporal dither is made to be averaged by
// the eye; 2 frames = 33 ms); the eye image is kEye, 320x240 with a 60 degree field (smaller than
// the renderer's 1024x768 default to keep the ray-cast eye within the test's time). Each probe
// starts at the first frame of its walk position in which the north wall's projector (the wall
// the viewer faces) shows a pattern pair, so scanning on against off compares real code planes.
// PROCAM_DISPLAY_DUMP=DIR writes PNGs: viewer vs desired side by side (corrected and uncorrected),
// the overlap map, the blend masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/ground_truth/viewer_metrics.hpp"
#include "firmware_host/sim_job/viewer_probe.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

constexpr int kFrames = 2;
const cv::Size kEye(320, 240);
constexpr double kFov = 60;
constexpr double kDesktopMm = 2000;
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
    ASSERT_TRUE(display_->setDesktop(picture_, kDesktopMm));
  }

  // The first frame from f on in which projector 0 shows a pattern slot.
  std::int64_t patternFrame(std::int64_t f) const {
    const auto shows = [&](std::int64_t g) {
      const auto& s = office_.plan.frame(g).projectors[0];
      return std::any_of(s.begin(), s.end(),
                         [](const sched::Slot& x) { return x.role == sched::SlotRole::Pattern; });
    };
    while (!shows(f)) ++f;
    return f;
  }

  test::Office office_;
  std::unique_ptr<DisplayPipeline> display_;
  cv::Mat picture_;
};

// docs/display_runtime.md's table, per eye position: the probe's first frame, the covered pixels
// and the uncorrected PSNR (the corrected one and the blend are held below at their own rules).
struct PublishedEye {
  std::int64_t frame;
  std::size_t covered;
  double uncorrected_db;
};
constexpr PublishedEye kPublished[3] = {
    {112, 49874, 21.85}, {222, 55320, 21.77}, {332, 42608, 20.43}};
// Pixel counts are agreements, held within 2 %: a rule for covered pixels that drops or adds more
// changes what every figure here is measured over.
constexpr double kCountTolerance = 0.02;
void expectCount(std::size_t measured, std::size_t published, const char* what) {
  EXPECT_NEAR(static_cast<double>(measured), static_cast<double>(published),
              kCountTolerance * static_cast<double>(published))
      << what;
}

TEST_F(ViewerWalk, CorrectedBeatsUncorrectedScanningIsInvisibleBlendIsUniform) {
  const std::string dump = dumpDir();
  host::ViewerProbe probe(*office_.world, *display_, picture_, kDesktopMm, kFrames);
  int position = 0;
  for (double t_s : {0.5, 2.5, 4.5}) {
    const auto t = sched::atNanos(static_cast<std::int64_t>(t_s * 1e9));
    const auto head = office_.world->viewerEye(t);
    ASSERT_TRUE(head) << "the office has no viewer path";
    const Gaze gaze{*head, kTarget};
    const std::int64_t f0 = patternFrame(office_.world->clock().frameAt(t));
    auto fig = probe.measure(gaze, f0, /*with_uncorrected=*/true);
    ASSERT_TRUE(fig) << fig.error();
    const PsnrFigures& good = fig->corrected;
    const PsnrFigures& bad = fig->uncorrected;
    std::printf(
        "eye %d at (%.0f, %.0f, %.0f) frames %lld..%lld: covered %zu of %d px; corrected PSNR "
        "%.2f dB (rms %.2f levels), uncorrected %.2f dB (rms %.2f); scanning on/off max %.2e "
        "mean %.2e levels; with one gain and offset %.2f dB (gain %.4g, offset %.4g); white "
        "field spread %.3f\n",
        position, (*head)[0], (*head)[1], (*head)[2], static_cast<long long>(f0),
        static_cast<long long>(f0 + kFrames - 1), good.pixels, kEye.area(), good.psnr_db,
        good.rms_levels, bad.psnr_db, bad.rms_levels, fig->scanning.max_levels,
        fig->scanning.mean_levels, fig->corrected_global.psnr_db, fig->global_fit.gain,
        fig->global_fit.offset, fig->white_spread);
    const PublishedEye& published = kPublished[position];
    EXPECT_EQ(f0, published.frame) << "eye " << position;
    EXPECT_GT(good.pixels, static_cast<std::size_t>(kEye.area() / 4)) << "too little is covered";
    expectCount(good.pixels, published.covered, "covered pixels");
    EXPECT_EQ(bad.pixels, good.pixels) << "both compare over the same covered pixels";
    // docs/display_runtime.md: 37.70-38.17 dB, held at the RMS error 1.5 times over (3.5 dB).
    EXPECT_GE(good.psnr_db, 37.70 - 3.5) << "eye " << position;
    // The independent measure (one gain and offset for the whole image, issue 21): 21.35-21.67
    // dB measured, held at the RMS error 1.5 times over (20 log10 1.5 = 3.5 dB less). Far below
    // the normalised figure (37.7-38.2 dB): the walls' and desk's reflectance, the projectors'
    // fall-off and the room's light are not compensated, and per-pixel normalisation divides
    // them out.
    EXPECT_GE(fig->corrected_global.psnr_db, 21.35 - 3.5) << "eye " << position;
    EXPECT_GT(fig->global_fit.gain, 0.0) << "eye " << position;
    // Brightness on its own: the white field's (p95 - p05) / median, 1.03-1.12 measured (the
    // white image varies by about three times across the desktop), held at 1.5x the highest.
    EXPECT_LE(fig->white_spread, 1.5 * 1.12) << "eye " << position;
    EXPECT_GT(fig->white_spread, 0.0) << "eye " << position;
    EXPECT_LE(bad.psnr_db, good.psnr_db - 6.0) << "eye " << position;
    // The uncorrected baseline both ways, its RMS error within 1.5 times of the published one
    // (3.5 dB either side): a better baseline would overstate what the correction gains.
    EXPECT_NEAR(bad.psnr_db, published.uncorrected_db, 3.5) << "eye " << position;
    EXPECT_GT(fig->scanning.pixels, 0u);
    // Imperceptibility: scanning on against off differs by at most 0.00003-0.00006 grey levels
    // (the hidden pair adds to flat light; what is left is rounding), held at 1.5 times the top.
    // A pattern plane whose complement were a frame off would differ by whole levels.
    EXPECT_LE(fig->scanning.max_levels, 1.5 * 0.00006) << "eye " << position;
    if (!dump.empty()) {
      const std::string base = dump + "/viewer" + std::to_string(position);
      cv::imwrite(base + "_corrected_vs_desired.png", fig->corrected_side_by_side);
      cv::imwrite(base + "_uncorrected_vs_desired.png", fig->uncorrected_side_by_side);
    }

    // Blend uniformity from the middle of the walk: each projector alone at full white.
    if (position == 1) {
      auto blend = probe.blend(gaze, f0);
      ASSERT_TRUE(blend) << blend.error();
      const BlendUniformity& u = blend->blended;
      const BlendUniformity& none = blend->unblended;
      std::printf(
          "blend: %zu single, %zu overlap px; single mean %.3f; overlap mean %.3f p05 %.3f p95 "
          "%.3f, within 10%% %.1f %%, within [min, max] %.1f %%; unblended overlap mean %.3f\n",
          u.single_pixels, u.overlap_pixels, u.single_mean, u.overlap_mean, u.overlap_p05,
          u.overlap_p95, 100 * u.overlap_within_10pct, 100 * u.overlap_within_bounds,
          none.overlap_mean);
      EXPECT_GT(u.overlap_pixels, 1000u) << "the walk's middle view should include overlaps";
      // docs/display_runtime.md's figures, their errors from 1 held at 1.5 times: single mean
      // 0.997, overlap mean 0.993, p05 0.900, p95 1.057; 99.4 % within the single lights' bounds
      // held at 99 %.
      EXPECT_NEAR(u.single_mean, 1.0, 1.5 * 0.003);
      EXPECT_NEAR(u.overlap_mean, 1.0, 1.5 * 0.007);
      EXPECT_GE(u.overlap_p05, 1.0 - 1.5 * 0.100);
      EXPECT_LE(u.overlap_p95, 1.0 + 1.5 * 0.057);
      EXPECT_GE(u.overlap_within_bounds, 0.99);
      // 92.9 % within 10 % of 1: the 7.1 % outside held at 1.5 times (10.65 %).
      EXPECT_GE(u.overlap_within_10pct, 1.0 - 1.5 * 0.071);
      expectCount(u.single_pixels, 21286, "single-projector pixels");
      expectCount(u.overlap_pixels, 33552, "overlap pixels");
      // Unblended, an overlap is the sum of its projectors: 2.004 published, its error from 2
      // (the two projectors of most overlaps) held at 1.5 times.
      EXPECT_NEAR(none.overlap_mean, 2.0, 1.5 * 0.004);
      if (!dump.empty()) {
        cv::imwrite(dump + "/blend_overlaps.png", blend->overlap);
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
