// The display drawn in the render task, as procamd's run stage does it: a SimUnit runs the
// shipped office with a DisplayFrameSource in its render task (the executive's worker thread,
// the EGL context made current there for each frame) and the hand-off's frame source in its
// present task. Every drawing happens off the calling (real-time) thread, no frame is repeated,
// and every frame the present task hands over is bit for bit the frame the same source makes
// inline for that frame (operator(), on this thread). Needs EGL (skips without it).
#include <gtest/gtest.h>

#include <map>
#include <thread>

#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_gl_thread.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

TEST(DisplayRenderTask, DrawsOnTheWorkerAndPresentHandsOverTheInlineFrames) {
  std::string why;
  render::EglContext* ctx = test::sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  auto office = test::loadOffice();
  ASSERT_TRUE(office) << office.error();
  DisplayOptions dopt;
  dopt.eye_size = {160, 120};
  dopt.shading.lit = false;
  auto display = DisplayPipeline::create(*ctx, office->calibration, office->plan, dopt);
  ASSERT_TRUE(display) << display.error();
  ASSERT_TRUE((*display)->setSurface(office->surface));
  ASSERT_TRUE((*display)->setDesktop(test::smoothPicture(dopt.eye_size), 2000));

  SimUnitOptions uopt;
  uopt.captures = false;  // the words are checked at the hand-over, not in the office's light
  auto unit = SimUnit::create(test::repoPath("hw/units/default.yaml"),
                              test::repoPath("hw/installations/office1998.yaml"), uopt);
  ASSERT_TRUE(unit) << unit.error();

  // The head steps 30 mm a frame: with a 100 mm threshold it is drawn again every fourth frame.
  const Gaze start{{1500, 500, 1650}, {1524, 3048, 1200}};
  const sched::Nanos period = sched::framePeriodForRate((*unit)->unit().timing.frame_rate_hz);
  sched::TimePoint t0{};
  bool have_t0 = false;
  const auto gazeAt = [&](sched::TimePoint t) -> std::optional<Gaze> {
    Gaze g = start;
    if (have_t0) g.head_mm[0] += 30.0 * static_cast<double>((t - t0) / period);
    return g;
  };
  FrameSourceOptions fso;
  fso.render_every = 60;
  fso.rerender_move_mm = 100;
  DisplayFrameSource source(**display, gazeAt, fso);
  DisplayFrameHandoff handoff((*display)->projectorCount());

  const auto caller = std::this_thread::get_id();
  int renders_on_caller = 0;
  std::string failure;
  std::map<std::int64_t, sched::TimePoint> starts;
  std::map<std::pair<std::int64_t, int>, cv::Mat> presented;
  RunHooks hooks;
  hooks.on_render = [&](const RenderRequest& r) {
    if (!have_t0) {
      t0 = r.start;
      have_t0 = true;
    }
    if (std::this_thread::get_id() == caller) ++renders_on_caller;
    starts[r.frame] = r.start;
    auto gl = GlContextScope::enter(*ctx);
    if (!gl) {
      failure = gl.error();
      return;
    }
    if (auto made = source.render(r, handoff); !made && failure.empty()) failure = made.error();
  };
  hooks.frame_source = [&](const FrameRequest& r) {
    cv::Mat m = handoff.take(r.projector, r.frame);
    presented[{r.frame, r.projector}] = m;
    return m;
  };
  const std::int64_t frames = 10;
  releaseCurrentGlContext();  // the worker draws during the run
  auto ran = (*unit)->run(frames, hooks);
  ASSERT_TRUE(ctx->makeCurrent());
  ASSERT_TRUE(ran) << ran.error();
  ASSERT_TRUE(failure.empty()) << failure;

  EXPECT_EQ(renders_on_caller, 0);
  EXPECT_EQ((*unit)->stats().present_repeats, 0u);
  EXPECT_EQ(handoff.counts().missing, 0u);
  // Frames 1..11 made (11 packs); drawn at 1 and when the head had moved 100 mm: 5, 9.
  EXPECT_EQ(source.counts().packs, static_cast<std::uint64_t>(frames + 1));
  EXPECT_EQ(source.counts().renders, 3u);
  EXPECT_EQ(source.counts().renders_moved, 2u);
  const int projectors = (*display)->projectorCount();
  ASSERT_EQ(presented.size(), static_cast<std::size_t>(frames * projectors));

  // The same frames made inline, here, by a fresh source fed the same requests in order.
  DisplayFrameSource inline_source(**display, gazeAt, fso);
  int compared = 0;
  for (std::int64_t f = 1; f <= frames; ++f) {
    for (int j = 0; j < projectors; ++j) {
      const auto& slots = (*unit)->plan().frame(f).projectors[static_cast<std::size_t>(j)];
      const cv::Mat want = inline_source({j, f, &slots, starts.at(f)});
      ASSERT_FALSE(want.empty()) << inline_source.lastError();
      const cv::Mat& got = presented.at({f, j});
      ASSERT_FALSE(got.empty()) << "frame " << f << " projector " << j;
      ASSERT_EQ(got.type(), CV_32SC1);
      cv::Mat diff;
      cv::compare(got, want, diff, cv::CMP_NE);
      EXPECT_EQ(cv::countNonZero(diff), 0) << "frame " << f << " projector " << j;
      ++compared;
    }
  }
  EXPECT_EQ(compared, frames * projectors);
  EXPECT_EQ(inline_source.counts().renders, 3u);  // the same drawing decisions
}

}  // namespace
}  // namespace procam::unit
