// The display pipeline's frames, checked against the renderer's own decoder and the plan: the
// simulation's PlaneWordFn reads the renderer's byte order (plane_order.hpp); the CPU packer
// reproduces the GPU packer bit for bit; every hidden pair is the code bit and its complement;
// test patterns replace content on one projector only and keep the pattern planes; scanning off
// zeroes the codes; stereo eyes sit an interpupillary distance apart; the true surface mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_packing.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/display/display_test_patterns.hpp"
#include "firmware_host/ground_truth/display_true_surface.hpp"
#include "firmware_host/unit/unit_codes.hpp"
#include "render/bitplane_decode.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

using sched::SlotRole;

TEST(DisplayPacking, PlaneWordReadsTheRenderersByteOrder) {
  std::mt19937 rng(8);
  cv::Mat frame(37, 53, CV_8UC4);
  cv::randu(frame, 0, 256);
  const cv::Mat words = rendererFrameWords(frame);
  for (int k = 0; k < 24; ++k) {
    const cv::Mat bits = render::planeBits(frame, k);
    for (int y = 0; y < frame.rows; ++y)
      for (int x = 0; x < frame.cols; ++x)
        ASSERT_EQ((words.at<std::uint32_t>(y, x) >> k) & 1u, bits.at<std::uint8_t>(y, x))
            << "slot " << k << " pixel " << x << "," << y;
  }
  EXPECT_EQ(rendererPlaneWord(frame, 3, 4), words.at<std::uint32_t>(4, 3));
}

TEST(DisplayPacking, RejectsBadInput) {
  const std::vector<sched::Slot> slots(24, sched::Slot{SlotRole::Display, sched::kLedGreen, 0});
  auto r = packDriveImage(cv::Mat(4, 4, CV_8UC1), slots, 0, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("CV_8UC3"), std::string::npos) << r.error();
  r = packDriveImage(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)), slots, 0,
                     cv::Mat(3, 4, CV_32SC1, cv::Scalar(0)));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("4x4"), std::string::npos) << r.error();
  // 24 display slots all with index 0: the packer's own check names the slot.
  r = packDriveImage(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)), slots, 0, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("display index"), std::string::npos) << r.error();
}

TEST(DisplayTestPatterns, NamesAndImages) {
  for (auto name : testPatternNames()) {
    auto p = parseTestPattern(name);
    ASSERT_TRUE(p) << p.error();
    EXPECT_EQ(testPatternName(*p), name);
  }
  auto bad = parseTestPattern("zebra");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("'zebra'"), std::string::npos);
  EXPECT_NE(bad.error().find("checkerboard"), std::string::npos);
  const cv::Size size(800, 600);
  EXPECT_EQ(cv::mean(makeTestPattern(TestPattern::White, size, 0))[0], 255.0);
  EXPECT_EQ(cv::mean(makeTestPattern(TestPattern::Black, size, 0))[0], 0.0);
  // 16 x 12 squares of 50 px: exactly half lit.
  EXPECT_DOUBLE_EQ(cv::mean(makeTestPattern(TestPattern::Checkerboard, size, 0))[0], 127.5);
  const cv::Mat ramp = makeTestPattern(TestPattern::GreyRamp, size, 0);
  EXPECT_EQ(ramp.at<cv::Vec3b>(300, 0)[0], 0);
  EXPECT_EQ(ramp.at<cv::Vec3b>(300, 799)[0], 255);
  for (int x = 1; x < size.width; ++x)
    ASSERT_GE(ramp.at<cv::Vec3b>(0, x)[1], ramp.at<cv::Vec3b>(0, x - 1)[1]) << x;
  const cv::Mat one = makeTestPattern(TestPattern::ProjectorNumber, size, 0);
  const cv::Mat two = makeTestPattern(TestPattern::ProjectorNumber, size, 1);
  EXPECT_GT(cv::norm(one, two, cv::NORM_L1), 0.0);
  const cv::Mat cross = makeTestPattern(TestPattern::Crosshair, size, 0);
  EXPECT_EQ(cross.at<cv::Vec3b>(300, 400)[0], 255);
  EXPECT_EQ(cross.at<cv::Vec3b>(150, 200)[0], 0);
}

TEST(DisplayTrueSurface, CoversTheRoomAndRefusesDegenerateShapes) {
  auto inst = hw::sim::loadInstallationFile(test::repoPath("hw/installations/office1998.yaml"));
  ASSERT_TRUE(inst) << inst.error();
  TrueSurfaceOptions o;
  o.quad_subdivisions = 2;
  auto m = trueSurfaceMesh(*inst, o);
  ASSERT_TRUE(m) << m.error();
  // Room 6 faces, desk 5 boxes, board 1 box (6 faces each), poster 1 quad; no person.
  EXPECT_EQ(m->triangleCount(), static_cast<std::size_t>((6 + 5 * 6 + 6 + 1) * 2 * 2 * 2));
  EXPECT_TRUE(render::checkMesh(*m, "true surface").empty());
  for (const auto& p : m->positions)
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(p[a], -1e-3f);
      ASSERT_LE(p[a], 3048.0f + 1e-3f);
    }
  auto bad = *inst;
  bad.objects[0].parts[0].shape.b = bad.objects[0].parts[0].shape.a;
  auto r = trueSurfaceMesh(bad);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("'desk' part 'top'"), std::string::npos) << r.error();
}

// One office and one pipeline for all the tests here (creating them and the blend masks takes
// seconds on llvmpipe); each test leaves the pipeline as it found it.
class DisplayPipelineOffice : public ::testing::Test {
 protected:
  struct Shared {
    render::EglContext* ctx = nullptr;
    std::string why;
    test::Office office;
    std::unique_ptr<DisplayPipeline> display;
  };
  static Shared& shared() {
    static Shared s = [] {
      Shared r;
      r.ctx = test::sharedContext(&r.why);
      if (r.ctx == nullptr) return r;
      auto office = test::loadOffice();
      if (!office) {
        r.why = office.error();
        return r;
      }
      r.office = std::move(*office);
      DisplayOptions opt;
      opt.eye_size = {256, 192};
      opt.shading.lit = false;
      auto d = DisplayPipeline::create(*r.ctx, r.office.calibration, r.office.plan, opt);
      if (!d) {
        r.why = d.error();
        return r;
      }
      r.display = std::move(*d);
      if (auto ok = r.display->setSurface(r.office.surface); !ok) r.why = ok.error();
      if (auto ok = r.display->setDesktop(test::smoothPicture(opt.eye_size), 2000); !ok)
        r.why = ok.error();
      return r;
    }();
    return s;
  }
  void SetUp() override {
    Shared& s = shared();
    if (s.ctx == nullptr) GTEST_SKIP() << "no EGL: " << s.why;
    ASSERT_TRUE(s.display && s.why.empty()) << s.why;
    ctx_ = s.ctx;
    display_ = s.display.get();
  }
  const test::Office& office() const { return shared().office; }
  // The first frame of the plan's cycle from `from` on whose pair is a pattern pair.
  std::int64_t patternFrame(std::int64_t from) const {
    for (std::int64_t f = from;; ++f)
      if (scanningProjector(f) >= 0) return f;
  }
  // The projector whose pattern pair is in frame f (the others are dark there), -1 if none.
  int scanningProjector(std::int64_t f) const {
    const auto& fp = shared().office.plan.frame(f);
    for (std::size_t j = 0; j < fp.projectors.size(); ++j)
      for (const auto& s : fp.projectors[j])
        if (s.role == SlotRole::Pattern) return static_cast<int>(j);
    return -1;
  }

  render::EglContext* ctx_ = nullptr;
  DisplayPipeline* display_ = nullptr;
  const Gaze gaze_{{1500, 500, 1650}, {1524, 3048, 1200}};
};

TEST_F(DisplayPipelineOffice, CpuPackerEqualsGpuPacker) {
  for (std::int64_t f : {0, 1, 13}) {
    auto frame = display_->renderFrame(gaze_, f);
    ASSERT_TRUE(frame) << frame.error();
    ASSERT_EQ(frame->packed.size(), 5u);
    for (int j = 0; j < display_->projectorCount(); ++j) {
      const cv::Mat drive = display_->renderer().driveImage(display_->rendererIndex(j));
      auto cpu =
          packDriveImage(drive, office().plan.frame(f).projectors[j], f, display_->codeWords(j));
      ASSERT_TRUE(cpu) << cpu.error();
      cv::Mat diff;
      cv::compare(*cpu, frame->packed[j], diff, cv::CMP_NE);
      EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "frame " << f << " projector " << j;
      // Real content where the eye looks (north: the north wall and the desk projectors), not a
      // dark frame: display planes lit. The others light walls the eye does not see.
      if (j == 0 || j == 4) {
        EXPECT_GT(cv::countNonZero(render::planeBits(frame->packed[j], 5)), 10000) << j;
      }
    }
  }
}

TEST_F(DisplayPipelineOffice, HiddenPairsCarryTheCodeAndAddToOnePlane) {
  int checked = 0;
  for (std::int64_t f = 0; f < static_cast<std::int64_t>(office().plan.frames.size()); f += 13) {
    const int j = scanningProjector(f);
    if (j < 0) continue;
    auto frame = display_->renderFrame(gaze_, f);
    ASSERT_TRUE(frame) << frame.error();
    const auto& slots = office().plan.frame(f).projectors[static_cast<std::size_t>(j)];
    const cv::Mat words = rendererFrameWords(frame->packed[static_cast<std::size_t>(j)]);
    const cv::Mat codes = display_->codeWords(j);
    for (std::size_t k = 0; k < slots.size(); ++k) {
      if (slots[k].role != SlotRole::Pattern) continue;
      const int p = slots[k].index;
      std::size_t c = 0;
      while (!(slots[c].role == SlotRole::Complement && slots[c].index == p)) ++c;
      for (int y = 0; y < words.rows; y += 3)
        for (int x = 0; x < words.cols; x += 3) {
          const std::uint32_t w = words.at<std::uint32_t>(y, x);
          const std::uint32_t bit = (codes.at<std::uint32_t>(y, x) >> p) & 1u;
          ASSERT_EQ((w >> k) & 1u, bit) << "frame " << f << " pattern " << p << " at " << x;
          ASSERT_EQ(((w >> k) & 1u) + ((w >> c) & 1u), 1u) << "frame " << f << " at " << x;
        }
      ++checked;
    }
    // The words are the unit's code set, the one the hidden-scan stream decodes.
    auto set = makeUnitCodeSet(office().plan.code_patterns, false, codes.size());
    ASSERT_TRUE(set) << set.error();
    for (std::size_t p = 0; p < set->patterns.size(); ++p)
      for (int y = 0; y < codes.rows; y += 7)
        for (int x = 0; x < codes.cols; x += 5)
          ASSERT_EQ((codes.at<std::uint32_t>(y, x) >> p) & 1u,
                    set->patterns[p].at<std::uint8_t>(y, x) ? 1u : 0u)
              << "pattern " << p << " at " << x << "," << y;
  }
  EXPECT_GE(checked, 3);
  // Scanning off: patterns dark, complements lit, everywhere.
  display_->setScanning(false);
  const std::int64_t f = patternFrame(0);
  const int j = scanningProjector(f);
  ASSERT_GE(j, 0);
  auto frame = display_->renderFrame(gaze_, f);
  ASSERT_TRUE(frame) << frame.error();
  const auto& slots = office().plan.frame(f).projectors[static_cast<std::size_t>(j)];
  ASSERT_TRUE(std::any_of(slots.begin(), slots.end(),
                          [](const sched::Slot& s) { return s.role == SlotRole::Pattern; }));
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const cv::Mat bits = render::planeBits(frame->packed[static_cast<std::size_t>(j)], int(k));
    if (slots[k].role == SlotRole::Pattern) {
      EXPECT_EQ(cv::countNonZero(bits), 0);
    } else if (slots[k].role == SlotRole::Complement) {
      EXPECT_EQ(cv::countNonZero(bits), static_cast<int>(bits.total()));
    }
  }
  display_->setScanning(true);
}

TEST_F(DisplayPipelineOffice, TestPatternReplacesOneProjectorsContent) {
  const std::int64_t f = 0;
  auto before = display_->renderFrame(gaze_, f);
  ASSERT_TRUE(before) << before.error();
  ASSERT_FALSE(display_->setTestPattern(7, TestPattern::White));
  for (TestPattern tp : {TestPattern::White, TestPattern::Black}) {
    ASSERT_TRUE(display_->setTestPattern(2, tp));
    auto after = display_->renderFrame(gaze_, f);
    ASSERT_TRUE(after) << after.error();
    for (int j = 0; j < 5; ++j) {
      if (j == 2) continue;
      cv::Mat diff;
      cv::compare(before->packed[j], after->packed[j], diff, cv::CMP_NE);
      EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << j;
    }
    const auto& slots = office().plan.frame(f).projectors[2];
    int display_planes = 0;
    for (const auto& s : slots) display_planes += s.role == SlotRole::Display;
    const cv::Mat lit =
        render::countLit(after->packed[2], slots, {SlotRole::Display}, slots[5].leds);
    double lo = 0, hi = 0;
    cv::minMaxLoc(lit, &lo, &hi);
    const double expect = tp == TestPattern::White ? display_planes : 0;
    EXPECT_EQ(lo, expect);
    EXPECT_EQ(hi, expect);
  }
  ASSERT_TRUE(display_->setTestPattern(2, std::nullopt));
  auto back = display_->renderFrame(gaze_, f);
  ASSERT_TRUE(back) << back.error();
  cv::Mat diff;
  cv::compare(before->packed[2], back->packed[2], diff, cv::CMP_NE);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
}

TEST_F(DisplayPipelineOffice, StereoEyesAreAnInterpupillaryDistanceApart) {
  DisplayOptions opt;
  opt.eye_size = {128, 96};
  opt.stereo = true;
  opt.ipd_mm = 64;
  auto d = DisplayPipeline::create(*ctx_, office().calibration, office().plan, opt);
  ASSERT_TRUE(d) << d.error();
  const glm::dvec3 left = (*d)->eyeView(gaze_, 10).centreInWorld();
  const glm::dvec3 right = (*d)->eyeView(gaze_, 11).centreInWorld();
  EXPECT_EQ((*d)->eyeOf(10), 0);
  EXPECT_EQ((*d)->eyeOf(11), 1);
  EXPECT_NEAR(glm::length(right - left), 64.0, 1e-6);
  // Looking (almost) north, the right eye is east of the left, and the head between them.
  EXPECT_GT(right.x - left.x, 63.0);
  const glm::dvec3 mid = 0.5 * (left + right);
  EXPECT_NEAR(mid.x, gaze_.head_mm[0], 1e-6);
  EXPECT_NEAR(mid.y, gaze_.head_mm[1], 1e-6);
  // Mono: the head itself every frame.
  const glm::dvec3 mono = display_->eyeView(gaze_, 11).centreInWorld();
  EXPECT_NEAR(glm::length(mono - glm::dvec3(1500, 500, 1650)), 0.0, 1e-6);
}

TEST_F(DisplayPipelineOffice, FrameSourceRendersOncePerFrameAndHandsOutWords) {
  DisplayFrameSource source(*display_, [&](sched::TimePoint) { return gaze_; });
  const std::int64_t f = 3;
  auto frame = display_->renderFrame(gaze_, f);
  ASSERT_TRUE(frame) << frame.error();
  for (int j = 0; j < display_->projectorCount(); ++j) {
    const auto& slots = office().plan.frame(f).projectors[static_cast<std::size_t>(j)];
    const cv::Mat words = source({j, f, &slots, {}});
    ASSERT_FALSE(words.empty()) << source.lastError();
    ASSERT_EQ(words.type(), CV_32SC1);
    cv::Mat diff;
    cv::compare(words, rendererFrameWords(frame->packed[static_cast<std::size_t>(j)]), diff,
                cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(diff), 0) << j;
  }
  EXPECT_EQ(source.renders(), 1u);
  // Another plan's slots are refused, by name.
  const std::vector<sched::Slot> other(24, sched::Slot{SlotRole::Dark, 0, -1});
  EXPECT_TRUE(source({0, f, &other, {}}).empty());
  EXPECT_NE(source.lastError().find("differ"), std::string::npos) << source.lastError();
}

// Drawn every 8 frames or when the head moved 50 mm; the frames in between are the last
// drawing packed with their own code planes, equal to a full render of that frame from the eye
// the drawing was made for.
TEST_F(DisplayPipelineOffice, FrameSourceDrawsOnCadenceAndMovementAndPacksEveryFrame) {
  Gaze gaze = gaze_;
  FrameSourceOptions opt;
  opt.render_every = 8;
  opt.rerender_move_mm = 50;
  DisplayFrameSource source(
      *display_, [&](sched::TimePoint) { return gaze; }, opt);
  const auto request = [&](std::int64_t f, int j) {
    const auto& slots = office().plan.frame(f).projectors[static_cast<std::size_t>(j)];
    return source({j, f, &slots, {}});
  };
  for (std::int64_t f = 10; f <= 18; ++f) ASSERT_FALSE(request(f, 0).empty()) << source.lastError();
  EXPECT_EQ(source.counts().renders, 2u);  // frames 10 and 18
  EXPECT_EQ(source.counts().renders_changed, 1u);
  EXPECT_EQ(source.counts().renders_cadence, 1u);
  EXPECT_EQ(source.counts().packs, 9u);
  // Frame 19, drawn at 18: every projector's words are a full render's of frame 19.
  auto full = display_->renderFrame(gaze, 19);
  ASSERT_TRUE(full) << full.error();
  for (int j = 0; j < display_->projectorCount(); ++j) {
    const cv::Mat words = request(19, j);
    ASSERT_FALSE(words.empty()) << source.lastError();
    cv::Mat diff;
    cv::compare(words, rendererFrameWords(full->packed[static_cast<std::size_t>(j)]), diff,
                cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(diff), 0) << j;
  }
  EXPECT_EQ(source.counts().renders, 2u);
  // A 30 mm step is not enough, 60 mm more is; invalidate() draws again at once.
  gaze.head_mm[0] += 30;
  ASSERT_FALSE(request(20, 0).empty());
  EXPECT_EQ(source.counts().renders, 2u);
  gaze.head_mm[0] += 60;
  ASSERT_FALSE(request(21, 0).empty());
  EXPECT_EQ(source.counts().renders_moved, 1u);
  source.invalidate();
  ASSERT_FALSE(request(22, 0).empty());
  EXPECT_EQ(source.counts().renders_changed, 2u);
  EXPECT_EQ(source.counts().renders, 4u);
  // No viewer position: the frame fails, named.
  DisplayFrameSource lost(*display_, [](sched::TimePoint) { return std::optional<Gaze>(); });
  const auto& slots = office().plan.frame(3).projectors[0];
  EXPECT_TRUE(lost({0, 3, &slots, {}}).empty());
  EXPECT_NE(lost.lastError().find("no viewer position for frame 3"), std::string::npos)
      << lost.lastError();
}

TEST_F(DisplayPipelineOffice, RefusesAMismatchedPlan) {
  auto plan = office().plan;
  plan.projectors = 3;
  auto d = DisplayPipeline::create(*ctx_, office().calibration, plan, {});
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().find("3 projectors"), std::string::npos) << d.error();
}

}  // namespace
}  // namespace procam::unit
