// The render task and its hand-off to the present task (DESIGN.md: the renderer makes the next
// frame in a worker task, the present task only hands it over and never waits):
//  - DisplayFrameHandoff gives a reader exactly the frame it asks for, keeps kDepth frames, and
//    under a writer and one reader per projector on threads of their own every frame taken is
//    the one published for that frame and projector, whole;
//  - RenderTask, bound by the SimUnit, asks for every frame once, two frames ahead (the first
//    release also for the next one), with the plan's slots and the frame's start; the present
//    task then takes every frame it presents from the hand-off, none repeated, and the office
//    shows it; a frame left unmade is a counted repeat; the same seed gives the same trace.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <limits>
#include <map>
#include <thread>
#include <vector>

#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/unit/unit_task_table.hpp"
#include "hw/sim/installation.hpp"
#include "tests/firmware_host/display_test_support.hpp"

namespace procam::unit {
namespace {

// A frame's words that say which frame and projector they are for, in every pixel.
cv::Mat wordsOf(std::int64_t frame, int projector, cv::Size size) {
  return cv::Mat(size, CV_32SC1, cv::Scalar(static_cast<double>(frame * 8 + projector)));
}
std::vector<cv::Mat> frameOf(std::int64_t frame, int projectors, cv::Size size) {
  std::vector<cv::Mat> w;
  for (int j = 0; j < projectors; ++j) w.push_back(wordsOf(frame, j, size));
  return w;
}
// The frame * 8 + projector a Mat was made for when all its pixels agree, else -1.
std::int64_t labelOf(const cv::Mat& m) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(m, &lo, &hi);
  return lo == hi ? static_cast<std::int64_t>(lo) : -1;
}

TEST(DisplayFrameHandoff, GivesExactlyTheFrameAskedForAndKeepsTheNewest) {
  const cv::Size size(16, 8);
  DisplayFrameHandoff h(3);
  EXPECT_TRUE(h.take(0, 0).empty());  // nothing yet
  ASSERT_TRUE(h.publish(5, frameOf(5, 3, size)));
  ASSERT_TRUE(h.publish(6, frameOf(6, 3, size)));
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(labelOf(h.take(j, 5)), 5 * 8 + j);
    EXPECT_EQ(labelOf(h.take(j, 6)), 6 * 8 + j);
  }
  // Another frame's words are never given instead: frame 7 is not there, frame 4 neither.
  EXPECT_TRUE(h.take(1, 7).empty());
  EXPECT_TRUE(h.take(1, 4).empty());
  EXPECT_EQ(h.counts().taken, 6u);
  EXPECT_EQ(h.counts().missing, 3u);
  // kDepth frames are kept: the oldest gives way.
  for (std::int64_t f = 7; f < 7 + DisplayFrameHandoff::kDepth - 1; ++f)
    ASSERT_TRUE(h.publish(f, frameOf(f, 3, size)));
  EXPECT_TRUE(h.take(0, 5).empty());
  for (std::int64_t f = 6; f < 7 + DisplayFrameHandoff::kDepth - 1; ++f)
    EXPECT_EQ(labelOf(h.take(0, f)), f * 8) << f;
  // A frame made again replaces itself and evicts nothing.
  auto again = frameOf(9, 3, size);
  again[2].setTo(cv::Scalar(1234));
  ASSERT_TRUE(h.publish(9, again));
  EXPECT_EQ(labelOf(h.take(2, 9)), 1234);
  EXPECT_EQ(labelOf(h.take(2, 6)), 6 * 8 + 2);
  EXPECT_EQ(h.counts().newest, 9);
  // A projector left out of a frame has nothing for it; the others do.
  auto partial = frameOf(10, 3, size);
  partial[1] = cv::Mat();
  ASSERT_TRUE(h.publish(10, partial));
  EXPECT_TRUE(h.take(1, 10).empty());
  EXPECT_EQ(labelOf(h.take(0, 10)), 80);
  // Bad input is named; bad requests are missing frames.
  auto short_frame = h.publish(11, frameOf(11, 2, size));
  ASSERT_FALSE(short_frame);
  EXPECT_NE(short_frame.error().find("2 projector frames, expected 3"), std::string::npos)
      << short_frame.error();
  auto negative = h.publish(-4, frameOf(0, 3, size));
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().find("frame -4"), std::string::npos) << negative.error();
  const auto missing = h.counts().missing;
  EXPECT_TRUE(h.take(3, 10).empty());
  EXPECT_TRUE(h.take(-1, 10).empty());
  EXPECT_EQ(h.counts().missing, missing + 2);
}

// A writer and one reader per projector, each on its own thread, as the render task and the
// present task (or the hardware unit's scanout threads) use it. The writer works at most two
// frames ahead of the slowest reader, as RenderTask does; every reader takes every frame, and
// every frame taken must be exactly the one published for it (a torn or mixed-up slot would
// show another label or a mix of two).
TEST(DisplayFrameHandoff, ConcurrentWriterAndReadersTakeEveryFrameWhole) {
  constexpr int kProjectors = 3;
  constexpr std::int64_t kFrames = 4000;
  const cv::Size size(32, 16);
  DisplayFrameHandoff h(kProjectors);
  std::array<std::atomic<std::int64_t>, kProjectors> done{};  // frames each reader has taken
  std::array<std::int64_t, kProjectors> wrong{};
  std::thread writer([&] {
    for (std::int64_t f = 0; f < kFrames; ++f) {
      for (auto& d : done)
        while (d.load(std::memory_order_acquire) < f - 2) std::this_thread::yield();
      auto r = h.publish(f, frameOf(f, kProjectors, size));
      if (!r) ADD_FAILURE() << r.error();
    }
  });
  std::vector<std::thread> readers;
  for (int j = 0; j < kProjectors; ++j)
    readers.emplace_back([&, j] {
      for (std::int64_t f = 0; f < kFrames; ++f) {
        cv::Mat m;
        while ((m = h.take(j, f)).empty()) std::this_thread::yield();
        if (labelOf(m) != f * 8 + j) ++wrong[static_cast<std::size_t>(j)];
        done[static_cast<std::size_t>(j)].store(f + 1, std::memory_order_release);
      }
    });
  writer.join();
  for (auto& r : readers) r.join();
  for (int j = 0; j < kProjectors; ++j) EXPECT_EQ(wrong[static_cast<std::size_t>(j)], 0) << j;
  EXPECT_EQ(h.counts().taken, static_cast<std::uint64_t>(kFrames * kProjectors));
  EXPECT_EQ(h.counts().published, static_cast<std::uint64_t>(kFrames));
}

TEST(UnitTaskTable, NamesTheRenderTaskAndRefusesItOnTheRealtimeThread) {
  auto unit = hw::loadUnitFile(test::repoPath("hw/units/default.yaml"));
  ASSERT_TRUE(unit) << unit.error();
  auto names = unitTaskNames(*unit);
  ASSERT_TRUE(names) << names.error();
  EXPECT_EQ(names->render, "render");
  for (auto& t : unit->timing.tasks)
    if (t.name == "render") t.thread = sched::TaskThread::Realtime;
  auto refused = unitTaskNames(*unit);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("default.yaml: tasks: render: thread 'realtime': expected "
                                 "'worker'"),
            std::string::npos)
      << refused.error();
}

// The SimUnit with a CPU "renderer" in its render task: each request publishes words labelled
// with their frame; the present task's frame source is the hand-off's.
struct RenderRun {
  std::vector<RenderRequest> requests;  // slots: valid during the run only
  std::vector<bool> slots_are_the_plans;
  std::vector<std::pair<std::int64_t, std::int64_t>> presented;  // frame asked, label got
  std::map<std::int64_t, sched::TimePoint> present_starts;       // frame -> start asked with
  UnitStats stats;
  DisplayFrameHandoff::Counts handoff;
};

RenderRun runWithRenderTask(SimUnit& u, std::int64_t frames, std::int64_t skip_frame = -1) {
  RenderRun out;
  const int projectors = static_cast<int>(u.unit().projectors.size());
  const cv::Size size(u.unit().projectors[0].width, u.unit().projectors[0].height);
  DisplayFrameHandoff handoff(projectors);
  RunHooks hooks;
  hooks.on_render = [&](const RenderRequest& r) {
    out.requests.push_back(r);
    out.slots_are_the_plans.push_back(r.slots != nullptr &&
                                      r.slots->projectors == u.plan().frame(r.frame).projectors);
    if (r.frame == skip_frame) return;  // "not finished in time"
    if (auto p = handoff.publish(r.frame, frameOf(r.frame, projectors, size)); !p)
      ADD_FAILURE() << p.error();
  };
  hooks.frame_source = [&](const FrameRequest& r) {
    cv::Mat m = handoff.take(r.projector, r.frame);
    out.presented.emplace_back(r.frame * 8 + r.projector, m.empty() ? -1 : labelOf(m));
    out.present_starts[r.frame] = r.start;
    return m;
  };
  auto ran = u.run(frames, hooks);
  EXPECT_TRUE(ran) << ran.error();
  out.stats = u.stats();
  out.handoff = handoff.counts();
  return out;
}

std::unique_ptr<SimUnit> makeUnit(bool captures) {
  SimUnitOptions opt;
  opt.captures = captures;
  auto u = SimUnit::create(test::repoPath("hw/units/default.yaml"),
                           test::repoPath("hw/installations/office1998.yaml"), opt);
  EXPECT_TRUE(u) << u.error();
  return u ? std::move(*u) : nullptr;
}

TEST(SimUnitRenderTask, MakesEveryFrameAheadAndPresentTakesEachOneWithoutRepeats) {
  auto u = makeUnit(/*captures=*/true);
  ASSERT_TRUE(u);
  const int projectors = static_cast<int>(u->unit().projectors.size());
  const std::int64_t frames = 24;
  const RenderRun a = runWithRenderTask(*u, frames);
  // Frames 1..frames+1 asked for once each, in order: the first release asks for 1 and 2, each
  // later release of frame f for f + 2.
  ASSERT_EQ(a.requests.size(), static_cast<std::size_t>(frames + 1));
  for (std::size_t i = 0; i < a.requests.size(); ++i) {
    const RenderRequest& r = a.requests[i];
    EXPECT_EQ(r.frame, static_cast<std::int64_t>(i) + 1);
    EXPECT_TRUE(a.slots_are_the_plans[i]) << r.frame;
    // Its start, predicted two frames ahead from the release, is the start the present task
    // asks with a frame later (on the frame lock's grid) but for the lock's small corrections.
    if (auto p = a.present_starts.find(r.frame); p != a.present_starts.end()) {
      EXPECT_LE(std::abs((r.start - p->second).count()), 50'000) << r.frame;
    }
  }
  // Every present took exactly its frame: frames 1..frames, every projector, nothing repeated.
  ASSERT_EQ(a.presented.size(), static_cast<std::size_t>(frames * projectors));
  for (const auto& [asked, got] : a.presented) EXPECT_EQ(got, asked);
  EXPECT_EQ(a.presented.back().first, frames * 8 + projectors - 1);
  EXPECT_EQ(a.stats.present_repeats, 0u);
  EXPECT_EQ(a.stats.presents, static_cast<std::uint64_t>(frames * projectors));
  EXPECT_EQ(a.handoff.missing, 0u);
  // The office shows the last frame handed over.
  for (int j = 0; j < projectors; ++j) {
    const int wj =
        u->world().projectorIndex(u->unit().projectors[static_cast<std::size_t>(j)].name);
    EXPECT_EQ(labelOf(u->light().frames(wj).wordsFor(std::numeric_limits<std::int64_t>::max())),
              frames * 8 + j);
  }
  // The executive ran the render task every frame, within its budget and without slips (on the
  // simulated clock compute takes no time; the present task's run is the hand-over alone).
  const auto& tasks = a.stats.last_run.tasks;
  for (const auto& t : tasks) {
    if (t.name == "render") {
      EXPECT_EQ(t.runs, static_cast<std::uint64_t>(frames));
      EXPECT_EQ(t.overruns, 0u);
      EXPECT_EQ(t.slips, 0u);
    }
    if (t.name == "present") {
      EXPECT_EQ(t.runs, static_cast<std::uint64_t>(frames));
      EXPECT_LE(t.max, t.budget);
    }
  }
  // A second run goes on from the unit's frame count and asks for its own next frames.
  const RenderRun b = runWithRenderTask(*u, 6);
  ASSERT_FALSE(b.requests.empty());
  EXPECT_EQ(b.requests.front().frame, frames + 1);
  EXPECT_EQ(b.requests.back().frame, frames + 7);
  EXPECT_EQ(b.stats.present_repeats, 0u);
  // The same seed gives the same trace.
  auto twin = makeUnit(/*captures=*/true);
  ASSERT_TRUE(twin);
  (void)runWithRenderTask(*twin, frames);
  const RenderRun b2 = runWithRenderTask(*twin, 6);
  EXPECT_EQ(b2.stats.trace_hash, b.stats.trace_hash);
}

TEST(SimUnitRenderTask, AFrameNotMadeIsACountedRepeatAndTheNextOneIsShown) {
  auto u = makeUnit(/*captures=*/false);
  ASSERT_TRUE(u);
  const int projectors = static_cast<int>(u->unit().projectors.size());
  const RenderRun r = runWithRenderTask(*u, 20, /*skip_frame=*/10);
  EXPECT_EQ(r.stats.present_repeats, static_cast<std::uint64_t>(projectors));
  EXPECT_EQ(r.handoff.missing, static_cast<std::uint64_t>(projectors));
  for (const auto& [asked, got] : r.presented)
    EXPECT_EQ(got, asked / 8 == 10 ? -1 : asked) << asked / 8;
}

}  // namespace
}  // namespace procam::unit
