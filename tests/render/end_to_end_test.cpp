// End to end on the seed's Figure 7 geometry (a board leaning on a wall on a desk): three
// overlapping projectors (gamma responses, one with lens distortion) render the desired image for
// a tracked eye; the simulated light path (light_path.hpp: drive image -> response -> lens ->
// surface -> eye, with shadows) gives what the viewer sees, which must match the desired image
// over the covered pixels within 3.5 dB of docs/rendering.md's PSNR (kPublished). The same viewer
// is then shown the conventional uncorrected single-pass projection (the desired image sent
// straight to the middle projector: no pass 2, no blending, no lens or response correction), which
// must be worse. Both figures are printed. PROCAM_RENDER_TEST_DUMP=DIR writes the images.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/render/light_path.hpp"

namespace procam::render::test {
namespace {

// Fewer pixels under AddressSanitizer (a Debug build): the same checks, a quarter of the work.
const cv::Size kProjector = smallTestSizes() ? cv::Size(200, 150) : cv::Size(400, 300);
const cv::Size kEye = smallTestSizes() ? cv::Size(160, 120) : cv::Size(320, 240);

// docs/rendering.md's figures for this test (issue 21: held within 1.5 times of the published
// RMS error, 20 log10 1.5 = 3.5 dB of PSNR): corrected 38.2 dB, uncorrected 17.4 dB at the full
// size; 36.0 and 17.6 dB at the half size of the sanitizer build.
struct PublishedDb {
  double corrected, uncorrected;
};
const PublishedDb kPublished = smallTestSizes() ? PublishedDb{36.0, 17.6} : PublishedDb{38.2, 17.4};
constexpr double kRmsOneAndAHalfDb = 3.5;

std::vector<ProjectorSetup> figure7Projectors() {
  std::vector<ProjectorSetup> s = {
      projectorAt({-900, 1900, 1600}, {-350, 300, 150}, kProjector, 50),
      projectorAt({0, 2000, 1700}, {0, 350, 150}, kProjector, 50),
      projectorAt({900, 1900, 1600}, {350, 300, 150}, kProjector, 50)};
  for (auto& p : s) p.response = ProjectorResponse::gamma(2.2);
  // Barrel distortion on the left projector: the lens warp must undo it.
  const cv::Mat k = (cv::Mat_<double>(1, 5) << -0.08, 0.02, 0, 0, 0);
  EXPECT_TRUE(s[0].model.setDistortion(k).has_value());
  return s;
}

void dump(const std::string& name, const cv::Mat& image) {
  if (const char* dir = std::getenv("PROCAM_RENDER_TEST_DUMP"))
    cv::imwrite(std::string(dir) + "/" + name, image);
}

TEST(EndToEnd, ViewerSeesTheDesiredImageOnFigure7) {
  std::string why;
  EglContext* ctx = sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  const Mesh surface = figure7(4);
  const std::vector<ProjectorSetup> setups = figure7Projectors();
  RendererOptions opt;
  opt.eye_size = kEye;
  opt.shading.lit = false;  // the desired image is the picture itself
  opt.blend.ramp_px = kProjector.width / 10.0;
  auto r = Renderer::create(*ctx, setups, opt);
  ASSERT_TRUE(r.has_value()) << r.error();
  Renderer& ren = **r;
  ASSERT_TRUE(ren.setSurface(surface).has_value());
  const PinholeView eye = eyeAt({250, 1300, 1900}, {0, 380, 250}, kEye, 55);
  const cv::Mat picture = smoothPicture(kEye, 3);
  ASSERT_TRUE(ren.setScene(desktopPlane(picture, eye, 1500)).has_value());
  auto ok = ren.renderDesired(eye);
  ASSERT_TRUE(ok.has_value()) << ok.error();
  ok = ren.renderProjectors();
  ASSERT_TRUE(ok.has_value()) << ok.error();
  const cv::Mat desired = ren.desiredImage();

  std::vector<cv::Mat> drive;
  for (int i = 0; i < ren.projectorCount(); ++i) drive.push_back(ren.driveImage(i));
  const RayCaster caster(surface);
  const ViewerImage seen = viewSurface(caster, eye, setups, drive);

  // The conventional way: the desired image resized onto the middle projector, alone.
  cv::Mat direct;
  cv::resize(desired, direct, kProjector, 0, 0, cv::INTER_AREA);
  std::vector<cv::Mat> single_drive(setups.size(),
                                    cv::Mat(kProjector, CV_8UC3, cv::Scalar::all(0)));
  single_drive[1] = direct;
  const ViewerImage uncorrected = viewSurface(caster, eye, setups, single_drive);

  // Covered pixels, less a one-pixel band along the coverage's own edge (an eye pixel there is
  // partly unlit surface; the light path samples its centre only).
  auto inner = [](const cv::Mat& covered) {
    cv::Mat m;
    cv::erode(covered, m, cv::Mat(), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    return m;
  };
  long n_corrected = 0, n_uncorrected = 0;
  const double corrected_db = psnr(seen.srgb, desired, inner(seen.covered), &n_corrected);
  const double uncorrected_db =
      psnr(uncorrected.srgb, desired, inner(uncorrected.covered), &n_uncorrected);
  std::printf(
      "end to end (Figure 7, 3 projectors %dx%d, eye %dx%d): corrected %.2f dB over %ld covered "
      "pixels; uncorrected single-pass projection (middle projector) %.2f dB over %ld pixels: "
      "%.2f dB worse\n",
      kProjector.width, kProjector.height, kEye.width, kEye.height, corrected_db, n_corrected,
      uncorrected_db, n_uncorrected, corrected_db - uncorrected_db);
  dump("e2e_desired.png", desired);
  dump("e2e_seen.png", seen.srgb);
  dump("e2e_uncorrected.png", uncorrected.srgb);
  for (int i = 0; i < ren.projectorCount(); ++i)
    dump("e2e_drive_" + std::to_string(i) + ".png", drive[static_cast<std::size_t>(i)]);

  // The projectors must light most of what the eye sees, or the figure means little.
  EXPECT_GT(n_corrected, kEye.area() / 3);
  EXPECT_GE(corrected_db, kPublished.corrected - kRmsOneAndAHalfDb);
  // The baseline both ways (its RMS error within 1.5 times of the published one, either side): a
  // better one would overstate what the correction gains, a worse one leave the page stale.
  EXPECT_NEAR(uncorrected_db, kPublished.uncorrected, kRmsOneAndAHalfDb);
  EXPECT_LT(uncorrected_db, corrected_db);
}

// A render whose projectors are left dark is far from the desired image: the light path and the
// PSNR can fail (guards against a simulation that just copies the desired image).
TEST(EndToEnd, DarkProjectorsFailTheBound) {
  const Mesh surface = figure7(4);
  const std::vector<ProjectorSetup> setups = figure7Projectors();
  const PinholeView eye = eyeAt({250, 1300, 1900}, {0, 380, 250}, kEye, 55);
  const std::vector<cv::Mat> dark(setups.size(), cv::Mat(kProjector, CV_8UC3, cv::Scalar::all(0)));
  const ViewerImage seen = viewSurface(RayCaster(surface), eye, setups, dark);
  EXPECT_GT(cv::countNonZero(seen.covered), kEye.area() / 3);
  EXPECT_LT(psnr(seen.srgb, smoothPicture(kEye, 3), seen.covered), 15.0);
}

}  // namespace
}  // namespace procam::render::test
