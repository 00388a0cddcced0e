// The display drawn in the render task, as procamd's run stage does it: a SimUnit runs the
// shipped office with a DisplayFrameSource in its render task (the executive's worker thread,
// the EGL context made current there for each frame) and the hand-off's frame source in its
// present task. Every drawing happens off the calling (real-time) thread, no frame is repeated,
// and every frame the present task hands over is bit for bit the frame the same source makes
// inline for that frame (operator(), on this thread). Needs EGL (skips without it).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <thread>

#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_gl_thread.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/unit/seated_lane.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

// The shipped office's display (its calibration, plan and surface), a smooth picture on a
// desktop 2 m before a 160x120 eye.
std::expected<std::unique_ptr<DisplayPipeline>, std::string> officeDisplay(
    render::EglContext& ctx) {
  auto office = test::loadOffice();
  if (!office) return std::unexpected(office.error());
  DisplayOptions dopt;
  dopt.eye_size = {160, 120};
  dopt.shading.lit = false;
  auto display = DisplayPipeline::create(ctx, office->calibration, office->plan, dopt);
  if (!display) return display;
  if (auto r = (*display)->setSurface(office->surface); !r) return std::unexpected(r.error());
  if (auto r = (*display)->setDesktop(test::smoothPicture(dopt.eye_size), 2000); !r)
    return std::unexpected(r.error());
  return display;
}

TEST(DisplayRenderTask, DrawsOnTheWorkerAndPresentHandsOverTheInlineFrames) {
  std::string why;
  render::EglContext* ctx = test::sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  auto display = officeDisplay(*ctx);
  ASSERT_TRUE(display) << display.error();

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

// Drawing on a lane of its own (the simulated job's way): the render task only packs, every
// frame, from the last finished drawing (whether it packs in time is the charged job's figure:
// the first packing of a new drawing has been measured at 28 ms against 3.5 ms, on either clock,
// and that is not yet understood). On the charged clock a drawing (five 800x600 projectors on
// llvmpipe) takes frames of unit time, and its picture is packed only from the frame its drawing
// ended on: the redraw latency is several frames. On the free clock the same drawing costs nothing
// and is packed from the next frame on.
// The sanitizer build (Debug, instrumented) runs several times slower than the build the unit's
// target stands for: the charged clock scales its CPU time back (the unit file's target
// cpu_scale), so the render task's budget binds as on the target and not on the instrumentation
// (under ASan at scale 1, 6 of 41 frames were not packed in time).
#if defined(__SANITIZE_ADDRESS__)
constexpr double kCpuScale = 0.1;
#else
constexpr double kCpuScale = 1.0;
#endif

std::vector<std::int64_t> redrawLatencies(sched::ClockCost cost) {
  std::string why;
  render::EglContext* ctx = test::sharedContext(&why);
  auto display = officeDisplay(*ctx);
  if (!display) {
    ADD_FAILURE() << display.error();
    return {};
  }
  SimUnitOptions uopt;
  uopt.captures = false;
  uopt.clock = {cost, kCpuScale, 1.0};
  auto unit = SimUnit::create(test::repoPath("hw/units/default.yaml"),
                              test::repoPath("hw/installations/office1998.yaml"), uopt);
  EXPECT_TRUE(unit) << unit.error();
  const sched::Nanos period = sched::framePeriodForRate((*unit)->unit().timing.frame_rate_hz);
  const auto gazeAt = [&](sched::TimePoint t) -> std::optional<Gaze> {
    return Gaze{{1500 + 30.0 * static_cast<double>(t.time_since_epoch() / period), 500, 1650},
                {1524, 3048, 1200}};
  };
  SeatedLane lane((*unit)->clock());
  std::mutex gl_mutex;
  FrameSourceOptions fso;
  fso.render_every = 60;
  fso.rerender_move_mm = 100;
  fso.async = {&lane, ctx, &gl_mutex, &(*unit)->clock()};
  DisplayFrameSource source(**display, gazeAt, fso);
  DisplayFrameHandoff handoff((*display)->projectorCount());
  EXPECT_TRUE(source.prime((*unit)->nextFrame(), (*unit)->clock().now()));
  std::string failure;
  RunHooks hooks;
  hooks.on_render = [&](const RenderRequest& r) {
    if (auto made = source.render(r, handoff); !made && failure.empty()) failure = made.error();
  };
  hooks.frame_source = [&](const FrameRequest& r) { return handoff.take(r.projector, r.frame); };
  releaseCurrentGlContext();  // the lane draws during the run
  auto ran = (*unit)->run(40, hooks);
  source.finishDrawing();
  EXPECT_TRUE(ctx->makeCurrent());
  EXPECT_TRUE(ran) << ran.error();
  EXPECT_TRUE(failure.empty()) << failure;
  EXPECT_GE(source.counts().renders, 3u);
  EXPECT_EQ(source.counts().packs, 41u);                // every frame the render task was asked for
  EXPECT_EQ(source.counts().before_first_drawing, 0u);  // primed before the run
  return source.counts().redraw_latency_frames;
}

TEST(DisplayRenderTask, DrawingsOnTheirOwnLaneDelayThePictureNotTheFrame) {
  std::string why;
  if (test::sharedContext(&why) == nullptr) GTEST_SKIP() << "no EGL: " << why;
  const auto charged = redrawLatencies(sched::ClockCost::Charged);
  ASSERT_GE(charged.size(), 2u);
  EXPECT_GE(*std::max_element(charged.begin() + 1, charged.end()), 3);
  const auto free = redrawLatencies(sched::ClockCost::Free);
  ASSERT_GE(free.size(), 2u);
  EXPECT_LE(*std::max_element(free.begin() + 1, free.end()), 2);
}

}  // namespace
}  // namespace procam::unit
