// The simulated unit through the real driver code: a hidden scan decodes to the office's true
// projector columns, the clean run keeps the executive's invariants, every injected fault is
// counted and recovered from without a restart, the same seed gives the same trace, and
// RigPlaneCapture matches the direct light-transport capture. (The hour: sim_unit_long_test.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "hw/sim/installation.hpp"
#include "vision/code_pattern.hpp"

namespace procam::unit {
namespace {

std::filesystem::path root() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}
std::string unitFile() {
  return (root() / "hw/units/default.yaml").string();
}
std::string officeFile() {
  return (root() / "hw/installations/office1998.yaml").string();
}

// The office with the person standing still: a code set spans 22 frames and a walking person
// smears it (change detection's business, not these tests').
hw::sim::Installation stillOffice() {
  auto inst = hw::sim::loadInstallationFile(officeFile());
  if (!inst) throw std::runtime_error(inst.error());
  for (auto& o : inst->objects)
    if (!o.path.waypoints.empty()) {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  return *inst;
}

SimUnitOptions options(bool captures, std::uint64_t seed = 1) {
  SimUnitOptions o;
  o.captures = captures;
  o.seed = seed;
  return o;
}

std::unique_ptr<SimUnit> makeUnit(SimUnitOptions opt, bool still = true) {
  auto unit = hw::loadUnitFile(unitFile());
  if (!unit) throw std::runtime_error(unit.error());
  auto inst = still ? stillOffice() : *hw::sim::loadInstallationFile(officeFile());
  auto u = SimUnit::create(std::move(*unit), std::move(inst), opt);
  if (!u) throw std::runtime_error(u.error());
  return std::move(*u);
}

// Ground truth on the projectors' true clock: the exposure lies wholly inside one slot, and it
// is the slot the capture claims. A capture that is valid must pass this.
bool exposureInsideSlot(SimUnit& u, const MatchedCapture& c) {
  const auto ov = u.world().clock().overlaps(c.exposure_start, c.exposure_start + c.exposure);
  // Start-of-exposure stamps travel through V4L2 in microseconds: allow 1 us at the ends.
  sched::Nanos in_slot{0};
  for (const auto& o : ov)
    if (o.slot == c.slot) in_slot += o.overlap;
  return in_slot >= c.exposure - sched::Nanos(1'000);
}

std::uint64_t framesTimesProjectors(const SimUnit& u, std::int64_t frames) {
  return static_cast<std::uint64_t>(frames) * u.unit().projectors.size();
}

TEST(SimUnit, AssignsLinesAndBuildsTheChain) {
  auto u = makeUnit(options(false));
  EXPECT_EQ(u->unit().cameras.size(), 2u);
  EXPECT_EQ(u->triggerLine(0), 0u);
  EXPECT_EQ(u->triggerLine(1), 1u);
  EXPECT_EQ(u->cameraInputLine(1), 33u);
  EXPECT_EQ(u->edgeProjector(), 0);
  EXPECT_FALSE(u->hasController(0));         // the default unit's projectors are "generic"
  EXPECT_EQ(u->plan().frames.size(), 110u);  // 5 projectors x (20 patterns + white + black)
}

TEST(SimUnit, BadFilesAreNamed) {
  auto u = SimUnit::create("/nonexistent/unit.yaml", officeFile());
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().find("/nonexistent/unit.yaml"), std::string::npos) << u.error();
  auto unit = hw::loadUnitFile(unitFile());
  ASSERT_TRUE(unit);
  unit->cameras[0].trigger_line = "gpiochip0:77";
  auto v = SimUnit::create(std::move(*unit), stillOffice());
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().find("trigger_line"), std::string::npos) << v.error();
  EXPECT_NE(v.error().find("gpiochip0:77"), std::string::npos) << v.error();
}

// The clean run: the frame lock follows the office's 35 ppm, no trigger is late, nothing is
// skipped, every projector gets a frame every frame, every trigger gives a matched frame.
TEST(SimUnit, CleanRunKeepsInvariantsAndPresentsEveryFrame) {
  auto u = makeUnit(options(false));
  std::map<int, std::int64_t> last_valid;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid) last_valid[c.camera] = c.frame;
  };
  constexpr std::int64_t kFrames = 600;
  ASSERT_TRUE(u->run(kFrames, hooks));
  const UnitStats s = u->stats();
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_EQ(s.triggers_late, 0u);
  EXPECT_EQ(s.frames_skipped, 0);
  EXPECT_EQ(s.triggers, static_cast<std::uint64_t>(kFrames) * 2);
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames));
  EXPECT_EQ(s.present_repeats, 0u);
  EXPECT_EQ(s.missed_triggers, 0u);
  EXPECT_EQ(s.captures, s.triggers);
  EXPECT_EQ(s.invalid_late + s.invalid_unmatched, 0u);
  // Only the frames before the lock locked are untrusted.
  EXPECT_LE(s.invalid_unlocked, 2u * 20);
  EXPECT_EQ(s.captures_valid + s.invalid_unlocked, s.captures);
  EXPECT_EQ(s.last_run.lock_state, sched::LockState::Locked);
  const double true_period = u->world().clock().truePeriodNs();
  EXPECT_NEAR(s.last_run.lock_period_ns, true_period, 20.0);
  EXPECT_GT(std::abs(s.last_run.lock_period_ns - 16'666'667.0), 400.0);  // 35 ppm: 583 ns
  for (const auto& t : s.last_run.tasks) EXPECT_EQ(t.slips, 0u) << t.name;
  EXPECT_EQ(last_valid[0], kFrames - 1);
  EXPECT_EQ(last_valid[1], kFrames - 1);
}

// In real time (SimUnitOptions::real_time) the same unit runs on the host's CLOCK_MONOTONIC: the
// frames take their real period, and whatever is late here is counted, never a wrong capture.
TEST(SimUnit, RunsInRealTimeOnTheHostsClock) {
  SimUnitOptions o = options(false);
  o.real_time = true;
  auto u = makeUnit(o);
  EXPECT_FALSE(u->clock().simulated());
  std::uint64_t valid_outside_slot = 0;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid && c.exposure.count() > 0 && !exposureInsideSlot(*u, c)) ++valid_outside_slot;
  };
  constexpr std::int64_t kFrames = 60;
  const sched::TimePoint before = u->clock().now();
  ASSERT_TRUE(u->run(kFrames, hooks));
  const sched::Nanos took = u->clock().now() - before;
  const UnitStats s = u->stats();
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_GE(took.count(), kFrames * 16'000'000) << "60 frames at 60 Hz take a second";
  EXPECT_GT(s.presents, 0u);
  EXPECT_EQ(valid_outside_slot, 0u);
  EXPECT_EQ(s.captures_valid + s.invalid_unlocked + s.invalid_late + s.invalid_unmatched,
            s.captures);
}

// A hidden scan of the north wall's projector through the whole chain: triggers over GPIO,
// frames over V4L2, matched, decoded by the hidden-scan stream.
TEST(SimUnit, HiddenScanDecodesToTheTrueColumns) {
  auto u = makeUnit(options(true));
  vision::DecodeOptions dopt;
  dopt.shadow_threshold = 10;  // the dim floor far from the projector (as light_decode_test)
  cv::Mat maps0;
  std::int64_t first = -1, last = -1;
  auto stream = HiddenScanStream::forUnit(*u, dopt, [&](const DecodedSet& d) {
    if (d.camera == 0 && d.projector == 0) {
      maps0 = d.maps->col.clone();
      first = d.first_frame;
      last = d.last_frame;
    }
  });
  ASSERT_TRUE(stream) << stream.error();
  int valid_outside_slot = 0, valid = 0;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid) {
      ++valid;
      if (!exposureInsideSlot(*u, c)) ++valid_outside_slot;
    }
    stream->consume(c);
  };
  // Frames 0-21 of the cycle scan projector 0; the first pass falls in the lock's warm-up.
  ASSERT_TRUE(u->run(132, hooks));
  EXPECT_EQ(valid_outside_slot, 0) << "of " << valid;
  ASSERT_FALSE(maps0.empty()) << "no complete set; rejected " << stream->counters().rejected;
  // A set starts only at its pass's first frame (the first pass, in the lock's warm-up, is
  // skipped), so the set is the second pass of the cycle, within one plan cycle (110 frames).
  EXPECT_GE(first, 0);
  EXPECT_GE(last, 110);
  EXPECT_LE(last, 131);
  EXPECT_LT(last - first, 110);
  EXPECT_EQ(stream->lastError(), "");
  EXPECT_GT(stream->counters().rejected, 0u);  // the warm-up's captures, never decoded

  const int wc = u->world().cameraIndex(u->unit().cameras[0].name);
  const int wp = u->world().projectorIndex(u->unit().projectors[0].name);
  u->light().prepare(wc, u->clock().now());
  const cv::Mat truth = u->light().trueProjectorPixels(wc, wp);
  int lit = 0, right = 0, wrong = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const float tx = truth.at<cv::Vec2f>(y, x)[0];
      if (std::isnan(tx)) continue;
      ++lit;
      const float col = maps0.at<float>(y, x);
      if (!std::isnan(col) && std::abs(col - std::floor(tx + 0.5f)) <= 1.0f)
        ++right;
      else if (!std::isnan(col))
        ++wrong;
    }
  ASSERT_GT(lit, 50000);
  std::printf("hidden scan, camera 0 / projector 0: %d of %d lit pixels right (%.2f%%), %d wrong\n",
              right, lit, 100.0 * right / lit, wrong);
  EXPECT_GE(static_cast<double>(right) / lit, 0.99) << right << " of " << lit;
  EXPECT_LE(wrong, lit / 1000) << wrong << " wrong of " << lit;
}

TEST(SimUnitFaults, DroppedFramesAreCountedAndNeverValid) {
  SimUnitOptions opt = options(false);
  opt.faults.drop_every = 7;
  opt.faults.drop_camera = 1;
  auto u = makeUnit(opt);
  std::uint64_t valid1 = 0;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid && c.camera == 1) ++valid1;
  };
  constexpr std::int64_t kFrames = 300;
  ASSERT_TRUE(u->run(kFrames, hooks));
  const UnitStats s = u->stats();
  EXPECT_EQ(s.sensor_drops, static_cast<std::uint64_t>(kFrames / 7));
  EXPECT_EQ(s.sequence_drops, s.sensor_drops);   // the driver saw each gap
  EXPECT_EQ(s.missed_triggers, s.sensor_drops);  // and each trigger without its frame
  EXPECT_EQ(s.captures, s.triggers - s.sensor_drops);
  EXPECT_LE(valid1, static_cast<std::uint64_t>(kFrames - kFrames / 7));
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames));
}

TEST(SimUnitFaults, StalledCameraIsRestartedAndRecovers) {
  SimUnitOptions opt = options(false);
  opt.faults.camera_stall = {.device = 0, .from = 100, .to = 160};
  auto u = makeUnit(opt);
  std::int64_t last_valid0 = -1, first_valid_after = -1;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (!c.valid || c.camera != 0) return;
    last_valid0 = c.frame;
    if (c.frame >= 160 && first_valid_after < 0) first_valid_after = c.frame;
    EXPECT_FALSE(c.frame >= 100 && c.frame < 159) << "a frame from the hung camera";
  };
  constexpr std::int64_t kFrames = 300;
  ASSERT_TRUE(u->run(kFrames, hooks));
  const UnitStats s = u->stats();
  EXPECT_EQ(s.camera_stalls, 1u);
  EXPECT_EQ(s.camera_restarts, 1u);
  EXPECT_EQ(s.camera_recoveries, 1u);
  EXPECT_GE(s.missed_triggers, 58u);
  EXPECT_LE(s.missed_triggers, 61u);
  EXPECT_EQ(last_valid0, kFrames - 1);
  EXPECT_GE(first_valid_after, 160);
  EXPECT_LE(first_valid_after, 162);
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames));
}

TEST(SimUnitFaults, LateWakesInvalidateTheirCapturesOnly) {
  SimUnitOptions opt = options(false);
  opt.faults.late_wake_every = 37;
  opt.faults.late_wake = sched::Nanos(1'500'000);  // two slots: past every trigger's margin
  auto u = makeUnit(opt);
  int valid_outside = 0, late_seen = 0, late_outside = 0;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid && !exposureInsideSlot(*u, c)) ++valid_outside;
    if (c.reason == "late trigger") {
      ++late_seen;
      if (!exposureInsideSlot(*u, c)) ++late_outside;
    }
  };
  constexpr std::int64_t kFrames = 600;
  ASSERT_TRUE(u->run(kFrames, hooks));
  const UnitStats s = u->stats();
  EXPECT_GT(s.injected_late_wakes, 20u);
  EXPECT_GE(s.triggers_late, s.injected_late_wakes);
  EXPECT_EQ(s.invalid_late, s.triggers_late);  // each late trigger's frame came back invalid
  EXPECT_EQ(static_cast<std::uint64_t>(late_seen), s.invalid_late);
  EXPECT_EQ(valid_outside, 0);
  // The truth check bites: the late ones really did expose outside their slot.
  EXPECT_EQ(late_outside, late_seen);
  EXPECT_EQ(s.frames_skipped, 0);
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames));
}

TEST(SimUnitFaults, WakesLateByFramesSkipThemAndKeepGoing) {
  SimUnitOptions opt = options(false);
  opt.faults.late_wake_every = 101;
  opt.faults.late_wake = sched::Nanos(40'000'000);  // over two frames
  auto u = makeUnit(opt);
  constexpr std::int64_t kFrames = 600;
  ASSERT_TRUE(u->run(kFrames));
  const UnitStats s = u->stats();
  EXPECT_GT(s.frames_skipped, 0);
  EXPECT_EQ(s.triggers_skipped, static_cast<std::uint64_t>(s.frames_skipped) * 2);
  EXPECT_EQ(s.frames, kFrames);
  // Every frame the executive ran presented all projectors; the skipped ones repeat the last.
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames - s.frames_skipped));
}

TEST(SimUnitFaults, UsbUnplugIsCountedAndTheControllerReprogrammed) {
  SimUnitOptions opt = options(false);
  opt.dlpc350_for_all = true;
  opt.faults.usb_unplug = {.device = 1, .from = 100, .to = 200};
  auto u = makeUnit(opt);
  ASSERT_TRUE(u->hasController(1));
  constexpr std::int64_t kFrames = 400;
  ASSERT_TRUE(u->run(kFrames));
  const UnitStats s = u->stats();
  // Diagnostics polls every 30 frames: 120, 150, 180 fall in the outage.
  EXPECT_GE(s.usb_errors, 3u);
  EXPECT_LE(s.usb_errors, 4u);
  EXPECT_EQ(s.controller_reprograms, 1u);
  EXPECT_GE(s.controller_reconnects, 1u);
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames));
  EXPECT_EQ(s.triggers_late, 0u);  // the USB work stays off the real-time thread
}

TEST(SimUnitFaults, VanishedProjectorIsCountedAndComesBack) {
  SimUnitOptions opt = options(false);
  opt.faults.projector_gone = {.device = 0, .from = 200, .to = 260};  // the lock's projector
  auto u = makeUnit(opt);
  std::int64_t last_valid = -1;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid) last_valid = c.frame;
  };
  constexpr std::int64_t kFrames = 400;
  ASSERT_TRUE(u->run(kFrames, hooks));
  const UnitStats s = u->stats();
  EXPECT_EQ(s.present_refused, 60u);
  EXPECT_EQ(s.projector_losses, 1u);
  EXPECT_EQ(s.projector_returns, 1u);
  EXPECT_EQ(s.presents, framesTimesProjectors(*u, kFrames) - 60);
  // Without its edges the lock held over: those captures were not trusted.
  EXPECT_GT(s.invalid_unlocked, 2u * 40);
  EXPECT_EQ(s.last_run.lock_state, sched::LockState::Locked);
  EXPECT_EQ(last_valid, kFrames - 1);
}

UnitStats runTraced(std::uint64_t seed) {
  SimUnitOptions opt = options(true, seed);
  opt.faults.drop_every = 5;
  opt.faults.late_wake_every = 13;
  opt.faults.late_wake = sched::Nanos(900'000);
  auto u = makeUnit(opt, /*still=*/false);
  if (auto r = u->run(12); !r) throw std::runtime_error(r.error());
  return u->stats();
}

TEST(SimUnit, SameSeedSameTrace) {
  const UnitStats a = runTraced(7), b = runTraced(7), c = runTraced(8);
  EXPECT_EQ(a.trace_hash, b.trace_hash);
  EXPECT_EQ(a.captures, b.captures);
  EXPECT_NE(a.trace_hash, c.trace_hash);
}

TEST(RigPlaneCapture, SameImagesAsTheLightTransportUpToNoise) {
  auto u = makeUnit(options(true));
  const cv::Size size(u->unit().projectors[0].width, u->unit().projectors[0].height);
  auto spec = vision::CodeSpec::make({.proj_width = size.width, .proj_height = size.height});
  ASSERT_TRUE(spec);
  const std::vector<cv::Mat> planes = {cv::Mat(size, CV_8UC1, cv::Scalar(255)),
                                       cv::Mat::zeros(size, CV_8UC1),
                                       spec->renderPlane(vision::Axis::kCols, 7, false)};
  RigPlaneCapture rig(*u);
  auto got = rig.capturePlanes(0, planes);
  ASSERT_TRUE(got) << got.error();
  ASSERT_EQ(got->size(), planes.size());

  auto world = hw::sim::OfficeWorld::create(stillOffice());
  ASSERT_TRUE(world);
  hw::sim::LightTransport light(**world);
  SimLightPlaneCapture direct(light);
  auto want = direct.capturePlanes(0, planes);
  ASSERT_TRUE(want) << want.error();
  ASSERT_EQ(rig.cameraCount(), direct.cameraCount());
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (int c = 0; c < rig.cameraCount(); ++c) {
      const cv::Mat& a = (*got)[i][static_cast<std::size_t>(c)];
      const cv::Mat& b = (*want)[i][static_cast<std::size_t>(c)];
      ASSERT_EQ(a.size(), b.size());
      ASSERT_EQ(a.type(), b.type());
      cv::Mat diff;
      cv::absdiff(a, b, diff);
      const double mean = cv::mean(diff)[0];
      const double far = cv::countNonZero(diff > 24) / static_cast<double>(diff.total());
      std::printf(
          "rig vs light transport, plane %zu camera %d: mean |diff| %.2f levels, %.3f%% "
          "over 24\n",
          i, c, mean, 100.0 * far);
      EXPECT_LT(mean, 3.0) << "plane " << i << " camera " << c;
      EXPECT_LT(far, 0.002) << "plane " << i << " camera " << c;
      if (i == 0) {
        EXPECT_GT(cv::mean(a)[0], cv::mean((*got)[1][static_cast<std::size_t>(c)])[0] + 10);
      }
    }
  EXPECT_EQ(rig.runs(), 1);
}

TEST(RigPlaneCapture, RefusesWrongPlanes) {
  auto u = makeUnit(options(true));
  RigPlaneCapture rig(*u);
  const std::vector<cv::Mat> bad = {cv::Mat::zeros(10, 10, CV_8UC1)};
  auto r = rig.capturePlanes(0, bad);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("expected CV_8UC1 800x600"), std::string::npos) << r.error();
  EXPECT_FALSE(rig.capturePlanes(9, bad));
}

// A signal's stop (RigCaptureOptions::stop, polled in every frame's present task) ends a
// capture within a frame of unit time, not after the set or its retries: asked 8 frames into
// the planes, the run is over one frame period later (plus the frame in flight's capture).
TEST(RigPlaneCapture, AStopEndsTheCaptureWithinAFrame) {
  auto u = makeUnit(options(true));
  const cv::Size size(u->unit().projectors[0].width, u->unit().projectors[0].height);
  const std::vector<cv::Mat> planes(30, cv::Mat(size, CV_8UC1, cv::Scalar(255)));
  const sched::Nanos period = sched::framePeriodForRate(u->unit().timing.frame_rate_hz);
  const RigCaptureOptions defaults;
  const sched::TimePoint asked = u->clock().now() + period * (defaults.lead_in + 8);
  int polls_after = 0;
  RigPlaneCapture rig(*u, {.stop = [&] {
    const bool stop = u->clock().now() >= asked;
    polls_after += stop ? 1 : 0;
    return stop;
  }});
  auto got = rig.capturePlanes(0, planes);
  ASSERT_FALSE(got) << "the capture ran to its end";
  EXPECT_NE(got.error().find("stopped after"), std::string::npos) << got.error();
  EXPECT_NE(got.error().find("of 30 planes"), std::string::npos) << got.error();
  EXPECT_EQ(rig.runs(), 1) << "a stopped capture is not retried";
  const double frames_after =
      static_cast<double>((u->clock().now() - asked).count()) / static_cast<double>(period.count());
  std::printf("stop asked at frame %d of the run: the run ended %.2f frames later (%s)\n",
              defaults.lead_in + 8, frames_after, got.error().c_str());
  EXPECT_GE(polls_after, 1);
  EXPECT_LE(frames_after, 1.35);  // docs/procamd.md: 0.90 frames, held at 1.5x
}

}  // namespace
}  // namespace procam::unit
