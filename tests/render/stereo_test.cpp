// Stereo (render/stereo.hpp): the eyes' geometry, the frame-sequential order, and end to end on
// Figure 7 through the simulated light path: a picture floating 500 mm in front of the surface
// (so the eyes disagree about where it lands on the board and wall) is rendered with
// renderStereoFrame for frames 0 and 1; each eye, looking at the frame meant for it, must see its
// own desired image within 3.5 dB of docs/rendering.md's PSNR, and better than it sees the other
// eye's frame.
#include <gtest/gtest.h>

#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "render/stereo.hpp"
#include "sched/plan_builder.hpp"
#include "tests/render/light_path.hpp"

namespace procam::render::test {
namespace {

TEST(Stereo, EyesAreTheHeadMovedAlongItsOwnX) {
  const PinholeView head = eyeAt({250, 1300, 1900}, {0, 380, 250}, {320, 240}, 55);
  const StereoEyes eyes = stereoEyes(head, 63.0);
  const glm::dvec3 l = eyes.left.centreInWorld(), r = eyes.right.centreInWorld(),
                   h = head.centreInWorld();
  EXPECT_NEAR(glm::length(r - l), 63.0, 1e-9);
  EXPECT_NEAR(glm::length(0.5 * (l + r) - h), 0.0, 1e-9);
  // Right of the head in its own image: the right eye's centre has device x = +31.5 in the head.
  EXPECT_NEAR(head.deviceOf(r).x, 31.5, 1e-9);
  EXPECT_NEAR(head.deviceOf(r).y, 0.0, 1e-9);
  EXPECT_NEAR(head.deviceOf(r).z, 0.0, 1e-9);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(eyes.left.world_to_device[c][k], head.world_to_device[c][k]);
  EXPECT_EQ(eyes.left.fx, head.fx);
  EXPECT_EQ(eyeOfFrame(0), Eye::kLeft);
  EXPECT_EQ(eyeOfFrame(1), Eye::kRight);
  EXPECT_EQ(eyeOfFrame(1440), Eye::kLeft);
  EXPECT_EQ(&eyes.of(Eye::kRight), &eyes.right);
}

TEST(Stereo, EachEyeSeesItsOwnFrame) {
  std::string why;
  EglContext* ctx = sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  const cv::Size proj = smallTestSizes() ? cv::Size(200, 150) : cv::Size(400, 300);
  const cv::Size eye_size = smallTestSizes() ? cv::Size(160, 120) : cv::Size(320, 240);
  const Mesh surface = figure7(4);
  std::vector<ProjectorSetup> setups = {projectorAt({-900, 1900, 1600}, {-350, 300, 150}, proj, 50),
                                        projectorAt({0, 2000, 1700}, {0, 350, 150}, proj, 50),
                                        projectorAt({900, 1900, 1600}, {350, 300, 150}, proj, 50)};
  RendererOptions opt;
  opt.eye_size = eye_size;
  opt.shading.lit = false;
  opt.blend.ramp_px = proj.width / 10.0;
  auto r = Renderer::create(*ctx, setups, opt);
  ASSERT_TRUE(r.has_value()) << r.error();
  Renderer& ren = **r;
  ASSERT_TRUE(ren.setSurface(surface).has_value());
  const PinholeView head = eyeAt({250, 1300, 1900}, {0, 380, 250}, eye_size, 55);
  const StereoEyes eyes = stereoEyes(head, 63.0);
  // The picture is a plane 1000 mm from the head; the surface is 1500-2100 mm away.
  ASSERT_TRUE(ren.setScene(desktopPlane(smoothPicture(eye_size, 6), head, 1000)).has_value());

  sched::UnitTiming unit;
  unit.projectors.resize(setups.size());
  sched::PlanRequest req;
  req.display_leds = "rgb";
  auto plan = sched::buildPlan(req, unit);
  ASSERT_TRUE(plan.has_value()) << plan.error();

  std::vector<cv::Mat> desired(2);
  std::vector<std::vector<cv::Mat>> drive(2);
  for (int f = 0; f < 2; ++f) {
    auto ok = ren.renderStereoFrame(eyes, plan->frame(f), f);
    ASSERT_TRUE(ok.has_value()) << ok.error();
    desired[static_cast<std::size_t>(f)] = ren.desiredImage();
    for (int i = 0; i < ren.projectorCount(); ++i)
      drive[static_cast<std::size_t>(f)].push_back(ren.driveImage(i));
  }
  const RayCaster caster(surface);
  const PinholeView* view[2] = {&eyes.left, &eyes.right};
  double same[2], cross[2];
  for (int e = 0; e < 2; ++e) {
    const auto es = static_cast<std::size_t>(e);
    const ViewerImage own = viewSurface(caster, *view[e], setups, drive[es]);
    const ViewerImage other = viewSurface(caster, *view[e], setups, drive[1 - es]);
    cv::Mat mask;
    cv::erode(own.covered, mask, cv::Mat(), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    same[e] = psnr(own.srgb, desired[es], mask);
    cross[e] = psnr(other.srgb, desired[es], mask);
  }
  std::printf(
      "stereo (frame-sequential, ipd 63 mm): left eye %.2f dB on its frame, %.2f dB on the right "
      "eye's; right eye %.2f dB on its frame, %.2f dB on the left eye's\n",
      same[0], cross[0], same[1], cross[1]);
  // docs/rendering.md's figures, each eye at its own (issue 21: PSNR within 3.5 dB, an RMS error
  // 1.5 times the published one): own frame 37.9 / 37.1 dB, the other eye's 18.8 / 18.7 dB at the
  // full size; 35.4 / 35.9 and 18.8 / 18.8 dB at the half size of the sanitizer build. The other
  // eye's frame is held both ways, as the end-to-end test's uncorrected baseline.
  const double published_same[2] = {smallTestSizes() ? 35.4 : 37.9, smallTestSizes() ? 35.9 : 37.1};
  const double published_cross[2] = {18.8, smallTestSizes() ? 18.8 : 18.7};
  constexpr double kRmsOneAndAHalfDb = 3.5;
  for (int e = 0; e < 2; ++e) {
    EXPECT_GE(same[e], published_same[e] - kRmsOneAndAHalfDb) << "eye " << e;
    EXPECT_NEAR(cross[e], published_cross[e], kRmsOneAndAHalfDb) << "eye " << e;
    EXPECT_LT(cross[e], same[e] - 1.0) << "eye " << e << ": the frames do not differ by eye";
  }
}

}  // namespace
}  // namespace procam::render::test
