// Hardware mode in the simulated office (issue 8): the unit file hw/units/office1998.yaml opened
// by unit::HardwareUnit through simUnitHardwareDevices(), so the real drivers (GpioEdgeSource on
// gpiochip0:17, GpioTriggerSink on :22/:23, V4l2Camera on /dev/video0 and 1, the scanout hand-off
// on DP-1..5) run against the office the SimUnit owns. Truth comes from the office itself: the
// projectors' true frame clock for the frame lock and the slots, the light transport's projector
// pixel per camera pixel for the decoded maps, and what the office shows for the display path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "firmware_host/daemon/test_card.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/sim_unit/sim_unit_devices.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/sim_gpio.hpp"
#include "hw/unit_description.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::unit {
namespace {

using sched::Nanos;

constexpr unsigned kFrameStartLine = 17;  // office1998.yaml: wall_north gpiochip0:17

std::string unitFile() {
  return (test::sourceDir() / "hw/units/office1998.yaml").string();
}

// The office with the person standing still: a code set spans 22 frames, and a walking person
// smears it (change detection's business, not this test's).
hw::sim::Installation stillOffice() {
  auto inst = hw::sim::loadInstallationFile(
      (test::sourceDir() / "hw/installations/office1998.yaml").string());
  if (!inst) throw std::runtime_error(inst.error());
  for (auto& o : inst->objects)
    if (!o.path.waypoints.empty()) {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  return *inst;
}

struct Office {
  std::unique_ptr<SimUnit> sim;
  std::unique_ptr<HardwareUnit> hu;
};

Office openOffice() {
  Office o;
  auto unit = hw::loadUnitFile(unitFile());
  if (!unit) throw std::runtime_error(unit.error());
  auto sim = SimUnit::create(*unit, stillOffice());
  if (!sim) throw std::runtime_error(sim.error());
  o.sim = std::move(*sim);
  auto devices = simUnitHardwareDevices(*o.sim);
  if (!devices) throw std::runtime_error(devices.error());
  HardwareUnitOptions opt;
  opt.v4l2_trigger_control = simUnitTriggerControl();
  auto hu = HardwareUnit::open(o.sim->unit(), o.sim->clock(), *devices, opt);
  if (!hu) throw std::runtime_error(hu.error());
  o.hu = std::move(*hu);
  return o;
}

// The exposure lies wholly inside the slot the capture claims, on the projectors' true clock.
// Start-of-exposure stamps travel through V4L2 in microseconds: 1 us allowed at the ends.
bool exposureInsideSlot(SimUnit& sim, const MatchedCapture& c) {
  Nanos in_slot{0};
  for (const auto& ov :
       sim.world().clock().overlaps(c.exposure_start, c.exposure_start + c.exposure))
    if (ov.slot == c.slot) in_slot += ov.overlap;
  return in_slot >= c.exposure - Nanos(1'000);
}

bool contains(const std::vector<std::string>& lines, const std::string& what) {
  for (const auto& l : lines)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

TEST(HardwareOffice, OpensTheOfficesDevicesByTheUnitFilesNames) {
  Office o = openOffice();
  const auto lines = o.hu->devices();
  EXPECT_TRUE(contains(lines, "GPIO chip gpiochip0: gpiochip0 = the simulated unit's")) << lines[0];
  EXPECT_TRUE(contains(lines, "camera cam_left: /dev/video0 (the simulated unit's"));
  EXPECT_TRUE(contains(lines, "camera cam_right: /dev/video1 (the simulated unit's"));
  EXPECT_TRUE(contains(lines, "scanout wall_north: DP-1: the simulated office's projector"));
  EXPECT_TRUE(contains(lines, "scanout desk: DP-5: the simulated office's projector desk"));
  EXPECT_EQ(o.hu->edgeProjector(), 0);
  // While the hardware unit holds the trigger lines the SimUnit cannot run on them, and says so.
  auto r = o.sim->run(2);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().find("already requested"), std::string::npos) << r.error();
  // Once it is gone, the SimUnit's own drivers take the devices back.
  o.hu.reset();
  ASSERT_TRUE(o.sim->run(2).has_value());
}

TEST(HardwareOffice, RefusesWhatTheSimulatedUnitCannotWire) {
  auto unit = hw::loadUnitFile(unitFile());
  ASSERT_TRUE(unit.has_value()) << unit.error();
  hw::UnitDescription u = *unit;
  u.projectors[0].frame_start_line = "gpiochip0:22";  // cam_left's trigger output
  auto sim = SimUnit::create(u, stillOffice());
  ASSERT_TRUE(sim.has_value()) << sim.error();
  auto d = simUnitHardwareDevices(**sim);
  ASSERT_FALSE(d.has_value());
  EXPECT_NE(d.error().find("office1998.yaml: projectors[0] 'wall_north' frame_start_line "
                           "'gpiochip0:22': line 22 is camera cam_left's trigger output"),
            std::string::npos)
      << d.error();

  // Devices the unit file does not name are not there.
  auto good = SimUnit::create(*unit, stillOffice());
  ASSERT_TRUE(good.has_value()) << good.error();
  auto devices = simUnitHardwareDevices(**good);
  ASSERT_TRUE(devices.has_value()) << devices.error();
  EXPECT_EQ(devices->gpio_chip("gpiochip1").error().code, drivers::ErrorCode::NotFound);
  EXPECT_EQ(devices->v4l2_node("/dev/video2").error().code, drivers::ErrorCode::NotFound);
  EXPECT_EQ(devices->scanout("HDMI-A-1").error().code, drivers::ErrorCode::NotFound);
  drivers::UsbDeviceId dlpc350;
  dlpc350.vendor = 0x0451;
  dlpc350.product = 0x6401;
  EXPECT_EQ(devices->usb(dlpc350).error().code, drivers::ErrorCode::NotFound);
  EXPECT_EQ(devices->libcamera("").error().code, drivers::ErrorCode::NotFound);
  // A connector drives one projector at a time, as a KMS master holds it.
  auto first = devices->scanout("DP-2");
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(devices->scanout("DP-2").error().code, drivers::ErrorCode::Busy);
  first->reset();
  EXPECT_TRUE(devices->scanout("DP-2").has_value());
}

// A hidden scan through the hardware unit: locked to the office's edges on gpiochip0:17, every
// valid exposure inside its slot, and the decoded maps against the light transport's truth.
TEST(HardwareOffice, ScansTheOfficeLockedToItsFrameEdges) {
  Office o = openOffice();
  SimUnit& sim = *o.sim;
  HardwareUnit& hu = *o.hu;
  const hw::UnitDescription& u = hu.unit();
  std::vector<cv::Size> cams, projs;
  for (const auto& c : u.cameras) cams.emplace_back(c.width, c.height);
  for (const auto& p : u.projectors) projs.emplace_back(p.width, p.height);
  vision::DecodeOptions dopt;
  dopt.shadow_threshold = 10;  // the dim floor far from the projector (as sim_unit_test)
  std::map<std::pair<int, int>, std::pair<cv::Mat, cv::Mat>> maps;  // (camera, projector)
  auto stream = HiddenScanStream::create(
      cams, projs, hu.plan().code_patterns, u.plan.references,
      static_cast<std::int64_t>(hu.plan().frames.size()), CV_8U, dopt, [&](const DecodedSet& s) {
        maps[{s.camera, s.projector}] = {s.maps->col.clone(), s.maps->row.clone()};
      });
  ASSERT_TRUE(stream.has_value()) << stream.error();
  int valid = 0, outside = 0;
  RunHooks hooks;
  hooks.on_capture = [&](const MatchedCapture& c) {
    if (c.valid) {
      ++valid;
      if (!exposureInsideSlot(sim, c)) ++outside;
    }
    stream->consume(c);
  };
  // Frames 0-21 of the cycle scan wall_north; the first pass falls in the lock's warm-up, the
  // second (frames 110-131) is the set decoded.
  constexpr std::int64_t kFrames = 132;
  ASSERT_TRUE(hu.run(kFrames, hooks).has_value());
  const UnitStats s = hu.stats();
  const HardwareCounters hc = hu.counters();

  // The lock followed the office's clock (35 ppm fast: 583 ns a frame) through the GPIO edges.
  // Its period is a least-squares slope through 32 edges with 3 us timestamp jitter, whose
  // standard error is 3000 / sqrt(32 (32^2 - 1) / 12) = 57 ns: within 4 of those of the truth,
  // and so further than 350 ns from the nominal period.
  EXPECT_EQ(s.last_run.lock_state, sched::LockState::Locked);
  const double true_period = sim.world().clock().truePeriodNs();
  EXPECT_NEAR(s.last_run.lock_period_ns, true_period, 230.0);
  EXPECT_GT(std::abs(s.last_run.lock_period_ns - 16'666'667.0), 350.0);
  EXPECT_GE(hc.frame_edges, static_cast<std::uint64_t>(kFrames - 2));
  EXPECT_EQ(hc.edge_errors, 0u);
  // The edges are on the line the unit file names, at the office's true frame starts (its
  // timestamp jitter is 3 us: within 4 sigma).
  const auto& pc = sim.world().clock();
  int rising = 0;
  for (const auto& t : sim.lendDevices().chip->transitions(kFrameStartLine)) {
    if (!t.level) continue;
    ++rising;
    const std::int64_t f = pc.frameAt(t.at + pc.nominalPeriod() / 2);
    EXPECT_LE(std::abs((t.at - pc.frameStart(f)).count()), 12'000) << "edge " << rising;
  }
  EXPECT_GE(rising, kFrames);

  // Every trigger gave one matched frame; only the warm-up's are untrusted; none is late.
  EXPECT_EQ(s.triggers, static_cast<std::uint64_t>(kFrames) * 2);
  EXPECT_EQ(s.captures, s.triggers);
  EXPECT_EQ(s.invalid_late + s.invalid_unmatched + s.missed_triggers, 0u);
  EXPECT_EQ(s.captures_valid + s.invalid_unlocked, s.captures);
  EXPECT_GT(s.captures_valid, s.captures * 3 / 4);
  EXPECT_EQ(static_cast<std::uint64_t>(valid), s.captures_valid);
  EXPECT_EQ(outside, 0) << "of " << valid;
  EXPECT_EQ(hc.scanout_errors, 0u);
  EXPECT_EQ(stream->lastError(), "");

  // Decoded (column, row) against the projector pixel the light transport says lights each
  // camera pixel: within one stripe (one projector pixel: 10 bits an axis) on both axes.
  ASSERT_TRUE(maps.count({0, 0}) == 1) << "no set of cam_left / wall_north";
  for (const auto& [pair, m] : maps) {
    const int wc = sim.world().cameraIndex(u.cameras[static_cast<std::size_t>(pair.first)].name);
    const int wp =
        sim.world().projectorIndex(u.projectors[static_cast<std::size_t>(pair.second)].name);
    sim.light().prepare(wc, sim.clock().now());
    const cv::Mat truth = sim.light().trueProjectorPixels(wc, wp);
    int decoded = 0, right = 0, lit = 0;
    for (int y = 0; y < truth.rows; ++y)
      for (int x = 0; x < truth.cols; ++x) {
        const cv::Vec2f t = truth.at<cv::Vec2f>(y, x);
        if (!std::isnan(t[0])) ++lit;
        const float col = m.first.at<float>(y, x), row = m.second.at<float>(y, x);
        if (std::isnan(col) || std::isnan(row)) continue;
        ++decoded;
        if (!std::isnan(t[0]) && std::abs(col - std::floor(t[0] + 0.5f)) <= 1.0f &&
            std::abs(row - std::floor(t[1] + 0.5f)) <= 1.0f)
          ++right;
      }
    std::printf("hardware mode, %s / %s: %d decoded of %d lit, %d within a stripe (%.2f%%)\n",
                u.cameras[static_cast<std::size_t>(pair.first)].name.c_str(),
                u.projectors[static_cast<std::size_t>(pair.second)].name.c_str(), decoded, lit,
                right, decoded > 0 ? 100.0 * right / decoded : 0.0);
    EXPECT_GT(decoded, lit / 2) << "pair " << pair.first << "/" << pair.second;
    EXPECT_GE(right, 0.95 * decoded) << "pair " << pair.first << "/" << pair.second;
  }
}

// Run mode's display path: the composer's frames go through the scanout threads as packed bytes,
// the office shows them from the projector frame the next vblank starts, and the cameras see the
// test card's bright regions brighter than its dark ones.
TEST(HardwareOffice, ShowsWhatTheScanoutsAreGivenInTheOffice) {
  Office o = openOffice();
  SimUnit& sim = *o.sim;
  HardwareUnit& hu = *o.hu;
  const hw::UnitDescription& u = hu.unit();
  std::vector<cv::Mat> cards;
  for (std::size_t j = 0; j < u.projectors.size(); ++j) {
    cv::Mat grey;
    cv::cvtColor(host::makeTestCard({u.projectors[j].width, u.projectors[j].height}), grey,
                 cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(hu.composer().setImage(static_cast<int>(j), grey).has_value());
    cards.push_back(grey);
  }
  const int wp0 = sim.world().projectorIndex(u.projectors[0].name);
  EXPECT_TRUE(sim.light().frames(wp0).wordsFor(0).empty()) << "dark before anything is shown";

  // What the scanout threads asked for, by (projector, unit frame).
  struct Asked {
    sched::TimePoint start;
    cv::Mat words;
  };
  std::mutex mu;
  std::map<std::pair<int, std::int64_t>, Asked> asked;
  RunHooks hooks;
  hooks.frame_source = [&](const FrameRequest& r) -> cv::Mat {
    auto m = hu.composer().compose(r.projector, *r.slots);
    if (!m) return {};
    std::lock_guard lk(mu);
    // A copy (the composer's cache owns its frames); the last few frames are enough.
    asked[{r.projector, r.frame}] = {r.start, m->clone()};
    asked.erase(asked.lower_bound({r.projector, INT64_MIN}),
                asked.lower_bound({r.projector, r.frame - 3}));
    return *m;
  };
  constexpr std::int64_t kFrames = 40;
  ASSERT_TRUE(hu.run(kFrames, hooks).has_value());
  const UnitStats s = hu.stats();
  EXPECT_EQ(hu.counters().scanout_errors, 0u) << hu.counters().last_error;
  EXPECT_EQ(s.presents + s.present_repeats, static_cast<std::uint64_t>(kFrames) * 5);
  EXPECT_GE(s.presents, static_cast<std::uint64_t>(kFrames - 4) * 5);

  // The office's current projector frame shows, bit for bit, the words asked for the unit frame
  // that starts with it (the lock puts the two starts within a slot of each other), unpacked
  // from the scanout's bytes. The scanning projector's frames differ from frame to frame, so an
  // off-by-one frame would show the neighbour's words.
  const auto& pc = sim.world().clock();
  const std::int64_t pframe = pc.frameAt(sim.clock().now());
  const Nanos slot = pc.nominalPeriod() / 24;
  int differs_from_previous = 0;
  std::lock_guard lk(mu);
  for (std::size_t j = 0; j < u.projectors.size(); ++j) {
    const int wj = sim.world().projectorIndex(u.projectors[j].name);
    const cv::Mat& shown = sim.light().frames(wj).wordsFor(pframe);
    ASSERT_FALSE(shown.empty()) << u.projectors[j].name;
    const Asked* match = nullptr;
    const Asked* previous = nullptr;
    for (const auto& [key, a] : asked) {
      if (key.first != static_cast<int>(j)) continue;
      if (std::abs((a.start - pc.frameStart(pframe)).count()) < slot.count()) {
        match = &a;
        auto prev = asked.find({key.first, key.second - 1});
        if (prev != asked.end()) previous = &prev->second;
      }
    }
    ASSERT_NE(match, nullptr) << "no request for projector frame " << pframe;
    EXPECT_EQ(cv::countNonZero(shown != match->words), 0) << u.projectors[j].name;
    if (previous != nullptr && cv::countNonZero(shown != previous->words) > 0)
      ++differs_from_previous;
  }
  EXPECT_GE(differs_from_previous, 1);

  // cam_left over the display slots of the frame shown (its own 500 us exposure in each), on
  // pixels lit by wall_north alone: the card's bright regions against its dark ones.
  const int wc = sim.world().cameraIndex(u.cameras[0].name);
  sim.light().prepare(wc, pc.frameStart(pframe));
  std::vector<cv::Mat> lit_by;
  for (std::size_t j = 0; j < u.projectors.size(); ++j)
    lit_by.push_back(
        sim.light().trueProjectorPixels(wc, sim.world().projectorIndex(u.projectors[j].name)));
  const sched::FramePlan* fp = nullptr;
  for (const auto& [key, a] : asked)
    if (key.first == 0 && std::abs((a.start - pc.frameStart(pframe)).count()) < slot.count())
      fp = &hu.plan().frame(key.second);
  ASSERT_NE(fp, nullptr);
  cv::Mat sum = cv::Mat::zeros(cv::Size(u.cameras[0].width, u.cameras[0].height), CV_32F);
  int display_slots = 0;
  for (int k = 0; k < hu.plan().slots_per_frame; ++k) {
    if (fp->projectors[0][static_cast<std::size_t>(k)].role != sched::SlotRole::Display) continue;
    const sched::TimePoint start = pc.slotStart(pframe, k) + Nanos(50'000);
    auto img = sim.light().capture({wc, start, u.timing.cameras[0].exposure});
    ASSERT_TRUE(img.has_value()) << img.error();
    cv::Mat f;
    img->convertTo(f, CV_32F);
    sum += f;
    ++display_slots;
  }
  ASSERT_GT(display_slots, 10);
  double bright = 0, dark = 0;
  int n_bright = 0, n_dark = 0;
  for (int y = 0; y < sum.rows; ++y)
    for (int x = 0; x < sum.cols; ++x) {
      const cv::Vec2f t = lit_by[0].at<cv::Vec2f>(y, x);
      if (std::isnan(t[0])) continue;
      bool alone = true;
      for (std::size_t j = 1; j < lit_by.size(); ++j)
        if (!std::isnan(lit_by[j].at<cv::Vec2f>(y, x)[0])) alone = false;
      if (!alone) continue;
      const int px = static_cast<int>(std::lround(t[0])), py = static_cast<int>(std::lround(t[1]));
      if (px < 0 || py < 0 || px >= cards[0].cols || py >= cards[0].rows) continue;
      const int v = cards[0].at<std::uint8_t>(py, px);
      if (v >= 200) {
        bright += sum.at<float>(y, x);
        ++n_bright;
      } else if (v <= 100) {
        dark += sum.at<float>(y, x);
        ++n_dark;
      }
    }
  ASSERT_GT(n_bright, 200);
  ASSERT_GT(n_dark, 200);
  bright /= n_bright;
  dark /= n_dark;
  std::printf(
      "cam_left over %d display slots: card >= 200 reads %.1f (%d px), <= 100 reads %.1f "
      "(%d px)\n",
      display_slots, bright, n_bright, dark, n_dark);
  EXPECT_GT(bright, 1.5 * dark);
}

}  // namespace
}  // namespace procam::unit
