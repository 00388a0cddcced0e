// A person walking through the scan of the shipped office (issue 8): every projector scanned in
// turn (22 planes and the references again, the person walking their loop at 300-400 mm/s all
// along), then the references once more (confirmScans), the model built with the true devices
// as its calibration and judged against the office as it is at the end. No model point may lie
// more than 50 mm off the true surface outside the person's volume at the end (the volume they
// filled during the last look, the 10 frames of references once more: 50 mm of walking; and
// depth-edge pixels apart: a defocused pixel straddling two surfaces has no one depth,
// depth_truth.hpp); with the
// motion check off, the same walk leaves thousands (the test can fail). Away from the person
// the depth stays what a still office gives (surface_model_projectors_test's whole-view bound).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/office_world.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::unit {
namespace {

constexpr double kGhostMm = 50;
// docs/surface_model_runtime.md's figures (docs/figures.md maps them): with the check, none
// (exact); 14,664 of 589,681 decoded pixels dropped during their sets and 4,119 at the end
// (counts, within 1 %); the person walks 650 mm (within 10 mm); away from the person 0.75 of the
// pixels modelled (within 0.01) at 2.11 mm RMS (held at surface_model_projectors_test's whole
// view, 2.9 mm, tighter than 1.5x). Without it: 1,553 ghosts, cam_left's floor 234 mm RMS and
// cam_right's west wall 185 mm (what the check prevents: within 1.5x either way).
constexpr double kAwayRmsMm = 2.9;
constexpr double kAwayCoverage = 0.75 - 0.01;
constexpr double kDecoded = 589681, kDropped = 14664, kDroppedLater = 4119;
constexpr double kPersonWalkedMm = 650;
constexpr double kGhostsWithoutTheCheck = 1553;
constexpr double kFloorWithoutTheCheckMm = 234, kWestWallWithoutTheCheckMm = 185;

struct Walked {
  std::size_t ghosts = 0;      // off the truth by more than kGhostMm, outside the person
  std::size_t away = 0;        // compared pixels outside the person and off edges
  std::size_t away_truth = 0;  // pixels that see a surface outside the person, off edges
  double away_rms_mm = 0;
  std::size_t dropped = 0, dropped_later = 0, decoded = 0;
  double person_moved_mm = 0;  // how far the person walked during the scan
  std::map<std::string, double>
      rms_mm;  // "camera surface": depth RMS against the office at the end
};

Walked scanWithThePersonWalking(bool motion) {
  auto inst = hw::sim::loadInstallationFile(
      (test::sourceDir() / "hw/installations/office1998.yaml").string());
  if (!inst) throw std::runtime_error(inst.error());
  auto world = hw::sim::OfficeWorld::create(std::move(*inst));
  if (!world) throw std::runtime_error(world.error());
  hw::sim::LightTransport light(**world);
  SimLightPlaneCapture capture(light);
  const auto& scene = (*world)->scene();
  const int person = scene.objectIndex("person");
  if (person < 0) throw std::runtime_error("the shipped office has no person");
  const cv::Vec3d start = scene.objectPose(person).T;

  UnitCalibration calib;  // the true devices stand in for the calibration
  for (int c = 0; c < (*world)->cameraCount(); ++c) {
    const auto& d = (*world)->camera(c);
    calib.cameras.push_back({d.name, d.model, d.world_to_device, 0.0, true});
  }
  for (int p = 0; p < (*world)->projectorCount(); ++p) {
    const auto& d = (*world)->projector(p);
    calib.projectors.push_back({d.name, d.model, d.world_to_device, 0.0, true});
  }
  // The job's decoding (stripe centres, as the hidden sets decode).
  ScanOptions opt;
  opt.decode.subpixel = false;
  opt.motion.enabled = motion;
  std::vector<ProjectorScan> scans;
  for (int p = 0; p < (*world)->projectorCount(); ++p) {
    auto spec = defaultScanCode((*world)->projector(p).model.size);
    if (!spec) throw std::runtime_error(spec.error());
    auto frames = vision::parseLayout(kFastScanLayout, *spec);
    if (!frames) throw std::runtime_error(frames.error());
    auto scan = scanProjector(capture, p, *spec, *frames, opt);
    if (!scan) throw std::runtime_error(scan.error());
    scans.push_back(std::move(*scan));
  }
  const std::int64_t confirm_from = capture.nextFrame();
  if (auto r = confirmScans(capture, scans, opt); !r) throw std::runtime_error(r.error());

  Walked w;
  std::vector<CodeMaps> maps;
  for (const auto& s : scans)
    for (std::size_t c = 0; c < s.cameras.size(); ++c) {
      maps.push_back({static_cast<int>(c), s.projector, s.cameras[c].col, s.cameras[c].row});
      if (c < s.motion.size()) {
        w.decoded += s.motion[c].decoded;
        w.dropped += s.motion[c].dropped;
        w.dropped_later += s.motion[c].dropped_later;
      }
    }
  auto model = SurfaceModel::create(calib);
  if (!model) throw std::runtime_error(model.error());
  if (auto r = model->build(maps); !r) throw std::runtime_error(r.error());

  // The office at the end: the last capture's frame.
  const sched::TimePoint end =
      (*world)->clock().slotStart(capture.nextFrame() - 1, 0) + sched::Nanos(60'000);
  w.person_moved_mm = cv::norm(scene.objectPose(person).T - start);
  const sched::TimePoint last_look_from =
      (*world)->clock().slotStart(confirm_from, 0) + sched::Nanos(60'000);
  double sq = 0;
  for (int c = 0; c < (*world)->cameraCount(); ++c) {
    // The person's volume during the last look at the office (the references once more, 10
    // frames in which they walk 50 mm): at its start and at its end.
    light.prepare(c, last_look_from);
    const cv::Mat surfaces_from = light.trueSurfaces(c).clone();
    light.prepare(c, end);
    auto rep = depthErrorInSimulation(light, c, model->worldPoints(c));
    if (!rep) throw std::runtime_error(rep.error());
    const cv::Mat surfaces = light.trueSurfaces(c);
    const cv::Mat edges = depthEdgeMask(light.trueDepth(c), surfaces);
    std::size_t ghosts = 0;
    for (int y = 0; y < surfaces.rows; ++y)
      for (int x = 0; x < surfaces.cols; ++x) {
        const int id = surfaces.at<int>(y, x);
        if (id == 0 || edges.at<std::uint8_t>(y, x)) continue;
        const int id_from = surfaces_from.at<int>(y, x);
        if (scene.surfaceName(id).rfind("person.", 0) == 0 ||
            (id_from != 0 && scene.surfaceName(id_from).rfind("person.", 0) == 0))
          continue;  // the person's volume
        ++w.away_truth;
        const float e = rep->error_mm.at<float>(y, x);
        if (std::isnan(e)) continue;
        ++w.away;
        sq += static_cast<double>(e) * e;
        if (std::abs(e) > kGhostMm) ++ghosts;
      }
    std::printf("motion check %s, %s: %zu points more than %.0f mm off outside the person\n",
                motion ? "on" : "off", rep->camera.c_str(), ghosts, kGhostMm);
    for (const auto& s : rep->surfaces) w.rms_mm[rep->camera + " " + s.surface] = s.rms_mm;
    for (const auto& s : rep->surfaces)
      std::printf("  %-18s %7zu px  mean %7.2f  RMS %7.2f  p99 %7.2f mm\n", s.surface.c_str(),
                  s.pixels, s.mean_mm, s.rms_mm, s.p99_mm);
    w.ghosts += ghosts;
  }
  w.away_rms_mm = w.away ? std::sqrt(sq / static_cast<double>(w.away)) : 0;
  std::printf(
      "motion check %s: person walked %.0f mm; %zu of %zu decoded pixels dropped during their "
      "set, %zu later; away from the person %zu of %zu pixels modelled, RMS %.2f mm; %zu "
      "ghosts\n",
      motion ? "on" : "off", w.person_moved_mm, w.dropped, w.decoded, w.dropped_later, w.away,
      w.away_truth, w.away_rms_mm, w.ghosts);
  return w;
}

// procamd holds the person still while the board is calibrated (OfficeWorld::setWalking, an
// addition for this): held, they stand where they were; let go, they walk on from there.
TEST(ScanMotion, AHeldPersonStandsAndThenWalksOnFromWhereTheyStood) {
  auto inst = hw::sim::loadInstallationFile(
      (test::sourceDir() / "hw/installations/office1998.yaml").string());
  ASSERT_TRUE(inst) << inst.error();
  hw::sim::PathSpec path;
  for (const auto& o : inst->objects)
    if (o.name == "person") path = o.path;
  ASSERT_FALSE(path.waypoints.empty());
  auto world = hw::sim::OfficeWorld::create(std::move(*inst));
  ASSERT_TRUE(world) << world.error();
  hw::sim::OfficeWorld& w = **world;
  const int person = w.scene().objectIndex("person");
  const cv::Vec3d start = w.scene().objectPose(person).T;
  ASSERT_TRUE(w.setWalking("person", false));
  w.setTime(sched::TimePoint(sched::Nanos(30'000'000'000)));  // 30 s: held all along
  EXPECT_LT(cv::norm(w.scene().objectPose(person).T - start), 1e-9);
  ASSERT_TRUE(w.setWalking("person", true));
  w.setTime(sched::TimePoint(sched::Nanos(32'000'000'000)));  // 2 s of walking
  const cv::Vec3d expected = hw::sim::poseOnPath(path, 2.0, {}).T;
  // Within a motion step (16.7 ms, 7 mm at their 400 mm/s) of the path 2 s in.
  EXPECT_LT(cv::norm(w.scene().objectPose(person).T - expected), 10.0)
      << "walked on from where they stood";
  EXPECT_GT(cv::norm(expected - start), 300.0);
  EXPECT_FALSE(w.setWalking("board", false));  // no path
  EXPECT_FALSE(w.setWalking("nobody", false));
}

TEST(ScanMotion, APersonWalkingThroughTheScanLeavesNoGhost) {
  const Walked off = scanWithThePersonWalking(false);
  // The walk is real: the person crossed the room, and without the check the model keeps them.
  EXPECT_GT(off.person_moved_mm, 300);
  EXPECT_GT(static_cast<double>(off.ghosts), kGhostsWithoutTheCheck / 1.5)
      << "the walking person must leave ghosts without the check";
  EXPECT_LT(static_cast<double>(off.ghosts), kGhostsWithoutTheCheck * 1.5);
  for (const auto& [surface, published] :
       {std::pair{"cam_left room.floor", kFloorWithoutTheCheckMm},
        std::pair{"cam_right room.wall_west", kWestWallWithoutTheCheckMm}}) {
    ASSERT_TRUE(off.rms_mm.contains(surface)) << surface;
    EXPECT_GT(off.rms_mm.at(surface), published / 1.5) << surface;
    EXPECT_LT(off.rms_mm.at(surface), published * 1.5) << surface;
  }

  const Walked on = scanWithThePersonWalking(true);
  EXPECT_EQ(on.ghosts, 0u);
  EXPECT_NEAR(static_cast<double>(on.decoded), kDecoded, 0.01 * kDecoded);
  EXPECT_NEAR(static_cast<double>(on.dropped), kDropped, 0.01 * kDropped);
  EXPECT_NEAR(static_cast<double>(on.dropped_later), kDroppedLater, 0.01 * kDroppedLater);
  EXPECT_NEAR(on.person_moved_mm, kPersonWalkedMm, 10);
  // What the check drops is the person's trail, not the office: still-office depth elsewhere.
  EXPECT_LT(on.away_rms_mm, kAwayRmsMm);
  EXPECT_GE(static_cast<double>(on.away) / static_cast<double>(on.away_truth), kAwayCoverage);
}

}  // namespace
}  // namespace procam::unit
