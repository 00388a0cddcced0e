// Hardware mode's stages end to end in the simulated office: the office's protocol-level devices
// behind HardwareDevices (unit/sim_unit_devices.hpp), opened by HardwareUnit through the real
// drivers, and on it the stages procamd runs without --simulate (host/hardware_stages.hpp,
// host/hardware_display.hpp): calibrate with the simulated technician's board session, scan into
// the surface model with that calibration, display the test card through the scanout threads.
// Checked against the office's truth: device poses, the model's depth on the walls, and what
// the viewer sees (the frames that reached the office, and the viewer probe's PSNR). The display's
// frames come from the render task through the hand-off (no repeat on a quiet run), and a
// projector knocked in the office while it displays is found drifted by the model's update,
// autocalibrated from its hidden codes and shown again with its new pose (the viewer's PSNR
// back within 1 dB of before the knock).
//
// Runtime: two of the five projectors (wall_north and wall_east) are calibrated, with three board
// views each (about 100 s on the 2-vCPU VM), the display runs 240 frames quiet and then 390
// with the knock; the rest stay dark. (With three views the desk projector's board is seen in
// only two: it needs more.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "firmware_host/daemon/hardware_display.hpp"
#include "firmware_host/daemon/hardware_stages.hpp"
#include "firmware_host/daemon/test_card.hpp"
#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/ground_truth/viewer_metrics.hpp"
#include "firmware_host/sim_job/viewer_probe.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/sim_unit/sim_unit_devices.hpp"
#include "firmware_host/tracker/tracker_fixed.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "hw/sim/installation.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

const cv::Vec3d kLookAt(1524, 3048, 1200);  // the north wall above the desk (job_display.cpp)
const cv::Vec3d kViewer(1500, 1500, 1200);  // office1998.yaml's viewer.position_m
constexpr std::int64_t kFrames = 240;
constexpr std::int64_t kProbeAt = 150;  // frames into the display run
// The knock (job_display.cpp's): wall_north turned by a degree about its own centre, early in
// a second display run long enough for two of its hidden code sets (a cycle is 110 frames).
constexpr int kKnocked = 0;
constexpr double kKnockDeg = 1.0;
constexpr std::int64_t kKnockAt = 10;
constexpr std::int64_t kKnockFrames = 390;

// Angle of the rotation between two poses' rotations, degrees.
double rotationBetweenDeg(const vision::Pose& a, const vision::Pose& b) {
  const cv::Matx33d d = a.R.t() * b.R;
  const double c = std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / CV_PI;
}

double pearson(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      const double u = a.at<float>(y, x), v = b.at<float>(y, x);
      sa += u;
      sb += v;
      saa += u * u;
      sbb += v * v;
      sab += u * v;
      ++n;
    }
  const double cov = sab / n - sa / n * sb / n;
  return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

TEST(HardwareStagesInOffice, CalibrateScanAndDisplayThroughTheHardwareUnit) {
  const auto dir = std::filesystem::temp_directory_path() / "procam_hw_stages";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto opened = host::OutputDir::open(dir);
  ASSERT_TRUE(opened.has_value()) << opened.error();
  const host::OutputDir out = *opened;
  auto loaded = hw::loadUnitFile((test::sourceDir() / "hw/units/office1998.yaml").string());
  ASSERT_TRUE(loaded.has_value()) << loaded.error();
  hw::UnitDescription desc = *loaded;
  auto installation = hw::sim::loadInstallationFile(
      (test::sourceDir() / "hw/installations/office1998.yaml").string());
  ASSERT_TRUE(installation.has_value()) << installation.error();
  hw::sim::Installation inst = *installation;
  // The person stands still while the unit measures (as in procamd's job).
  for (auto& o : inst.objects)
    if (!o.path.waypoints.empty()) {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  unit::SimChessboard board;
  ASSERT_TRUE(unit::addSimChessboard(inst, board, dir).has_value());
  auto sim = unit::SimUnit::create(desc, inst);
  ASSERT_TRUE(sim.has_value()) << sim.error();
  auto& world = (*sim)->world();
  auto devices = unit::simUnitHardwareDevices(**sim);
  ASSERT_TRUE(devices.has_value()) << devices.error();
  unit::HardwareUnitOptions hopt;
  hopt.v4l2_trigger_control = unit::simUnitTriggerControl();  // procamd's --trigger-control
  auto hu = unit::HardwareUnit::open(desc, (*sim)->clock(), *devices, hopt);
  ASSERT_TRUE(hu.has_value()) << hu.error();

  // ---- Calibrate: the simulated technician's session, three projectors, three views each.
  unit::BoardPoseOptions bpo;
  bpo.views_per_projector = 3;
  const auto poses = unit::planBoardPoses(world, board, bpo);
  unit::BoardSession session = unit::simBoardSession(world, board, poses);
  const std::vector<int> keep{0, 1};  // wall_north (behind the desk), wall_east
  for (int p = 0; p < static_cast<int>(session.views.size()); ++p)
    if (std::find(keep.begin(), keep.end(), p) == keep.end()) {
      session.views[static_cast<std::size_t>(p)] = 0;
      session.no_views[static_cast<std::size_t>(p)] = "left out of this test (runtime)";
    }
  host::HardwareCalibrateOptions copt;
  copt.camera0_world_to_device = unit::surveyedCamera0(world);
  auto cal = host::calibrateOnUnit(**hu, session, copt, out);
  ASSERT_TRUE(cal.has_value()) << cal.error();
  ASSERT_TRUE(world.moveObject(board.object, unit::parkedBoardPose(inst)).has_value());
  EXPECT_TRUE(std::filesystem::exists(dir / "calib.yml"));
  auto truth = unit::compareWithTruth(cal->result, world);
  ASSERT_TRUE(truth.has_value()) << truth.error();
  std::printf("%s", truth->markdown().c_str());
  for (const auto& d : truth->devices) {
    const bool wanted =
        !d.projector || std::find_if(keep.begin(), keep.end(), [&](int p) {
                          return desc.projectors[static_cast<std::size_t>(p)].name == d.name;
                        }) != keep.end();
    if (!wanted) {
      EXPECT_FALSE(d.calibrated) << d.name;
      continue;
    }
    ASSERT_TRUE(d.calibrated) << d.name << ": " << d.detail;
    EXPECT_LT(d.focalPct(), 1.0) << d.name;
    EXPECT_LT(d.position_mm, 15.0) << d.name;
    EXPECT_LT(d.rotation_deg, 0.5) << d.name;
  }

  // ---- Scan with that calibration: the model's depth against the office's truth.
  auto scan = host::scanOnUnit(**hu, cal->result.calibration, out);
  ASSERT_TRUE(scan.has_value()) << scan.error();
  EXPECT_TRUE(std::filesystem::exists(dir / "model.ply"));
  std::size_t wall_pixels = 0;
  for (int cam = 0; cam < static_cast<int>(desc.cameras.size()); ++cam) {
    EXPECT_TRUE(std::filesystem::exists(
        dir / ("depth_" + desc.cameras[static_cast<std::size_t>(cam)].name + ".png")));
    auto rep = unit::depthErrorInSimulation((*sim)->light(), cam, scan->model.worldPoints(cam));
    ASSERT_TRUE(rep.has_value()) << rep.error();
    std::printf("%s", unit::depthErrorTable({*rep}).c_str());
    for (const auto& s : rep->surfaces)
      if (s.surface.find("wall") != std::string::npos && s.pixels >= 2000) {
        // The north wall (what the viewer looks at) faces both cameras: a few mm, as in the
        // simulated job. The east wall from cam_left is at a grazing angle, through a
        // projector calibrated from three views (measured 6.1 mm, p99 24 mm).
        const double limit = s.surface == "room.wall_north" ? 4.0 : 8.0;
        EXPECT_LT(s.rms_mm, limit)
            << desc.cameras[static_cast<std::size_t>(cam)].name << " " << s.surface;
        wall_pixels += s.pixels;
      }
  }
  EXPECT_GT(wall_pixels, 20000u);

  // ---- Display: the test card for a viewer in the office, through the scanouts.
  auto tracker = unit::FixedTracker::create(kViewer);
  ASSERT_TRUE(tracker.has_value()) << tracker.error();
  const std::int64_t start = (*hu)->nextFrame();
  const auto before = (*hu)->stats();
  host::HardwareDisplayOptions dopt;
  dopt.frames = kFrames;
  dopt.eye_size = {320, 240};
  dopt.look_at_mm = kLookAt;
  std::optional<host::ViewerFigures> figures;
  render::PinholeView probed_view;
  cv::Mat desired;
  std::int64_t probed_frame = -1;
  std::string probe_error;
  const cv::Mat card = host::makeTestCard(dopt.eye_size);
  dopt.on_frame = [&](std::int64_t frame, unit::DisplayPipeline& display, const unit::Gaze& gaze) {
    if (probed_frame >= 0 || frame < start + kProbeAt) return;
    probed_frame = frame;
    host::ViewerProbe probe(world, display, card, dopt.desktop_distance_mm, 2);
    auto f = probe.measure(gaze, frame, false);
    if (!f) {
      probe_error = f.error();
      return;
    }
    figures = std::move(*f);
    probed_view = display.eyeView(gaze, frame);
    auto d = display.renderDrives(gaze, frame);
    if (d) desired = d->desired.clone();
  };
  auto shown = host::displayOnUnit(**hu, (*sim)->clock(), cal->result.calibration, scan->model,
                                   *tracker, dopt);
  ASSERT_TRUE(shown.has_value()) << shown.error();
  std::printf("%s", shown->markdown.c_str());
  const auto after = (*hu)->stats();
  // Every projector got a frame every frame; none was repeated for want of one.
  EXPECT_GE(after.presents - before.presents,
            static_cast<std::uint64_t>(kFrames - 2) * desc.projectors.size());
  EXPECT_EQ(after.present_repeats, before.present_repeats);
  EXPECT_EQ(shown->present_repeats, 0u);
  EXPECT_GT(shown->sets_decoded, 0u);
  // The frames came from the render task through the hand-off: every frame of the run published
  // (the render task works two ahead), every projector frame shown taken from it, none missing.
  std::printf("hand-off: %llu frames published, %llu taken, %llu missing; %llu presents\n",
              static_cast<unsigned long long>(shown->frames_published),
              static_cast<unsigned long long>(shown->frames_taken),
              static_cast<unsigned long long>(shown->frames_missing),
              static_cast<unsigned long long>(shown->presents));
  EXPECT_GE(shown->frames_published, static_cast<std::uint64_t>(kFrames));
  EXPECT_LE(shown->frames_published, static_cast<std::uint64_t>(kFrames + 2));
  EXPECT_EQ(shown->frames_missing, 0u);
  EXPECT_EQ(shown->frames_taken, shown->presents);
  EXPECT_EQ(shown->presents, after.presents - before.presents);
  // A quiet office: the updates report no drift.
  EXPECT_TRUE(shown->drifts.empty());
  EXPECT_TRUE(shown->drifted_cameras.empty());

  // What the display pipeline makes is close to the desired image for this viewer...
  ASSERT_TRUE(probe_error.empty()) << probe_error;
  ASSERT_TRUE(figures.has_value());
  std::printf("viewer probe at frame %lld: corrected PSNR %.1f dB over %zu pixels\n",
              static_cast<long long>(probed_frame - start), figures->corrected.psnr_db,
              figures->corrected.pixels);
  EXPECT_GE(figures->corrected.psnr_db, 31.0);  // measured 31.7-31.9 dB
  EXPECT_GT(figures->corrected.pixels, 5000u);
  // ...and it reached the office: the eye image of the frame the projectors show now (the card
  // is head-locked and the viewer still, so every frame shows it) follows the desired image.
  ASSERT_FALSE(desired.empty());
  const hw::sim::EyeView eye = unit::simEye(probed_view);
  const cv::Mat seen = (*sim)->light().eyeImage(
      eye, sched::atNanos(sched::toNanos((*sim)->clock().now()) - 8'000'000));
  const cv::Mat want = unit::desiredLinear(desired);
  cv::Mat want_grey;
  if (want.channels() == 3)
    cv::cvtColor(want, want_grey, cv::COLOR_BGR2GRAY);
  else
    want_grey = want;
  cv::Mat seen_grey;
  if (seen.channels() == 3)
    cv::cvtColor(seen, seen_grey, cv::COLOR_BGR2GRAY);
  else
    seen_grey = seen;
  const cv::Mat mask = unit::displaySurfacePixels(world, eye);
  const double r = pearson(seen_grey, want_grey, mask);
  std::printf("office eye image against the desired image: correlation %.3f\n", r);
  EXPECT_GT(r, 0.5);  // measured 0.65: albedo, fall-off and the dark projectors remain

  // ---- A projector knocked while the unit displays: drift, autocalibration, display rebuilt.
  const vision::Pose calibrated_pose =
      cal->result.calibration.projectors[static_cast<std::size_t>(kKnocked)].world_to_device;
  const double error_before_deg =
      rotationBetweenDeg(calibrated_pose, world.projector(kKnocked).world_to_device);
  const std::int64_t knock_start = (*hu)->nextFrame();
  double psnr_knocked = 0, psnr_recovered = 0;
  bool rebuilt = false, knocked = false;
  std::int64_t recovered_probe_at = -1;
  std::vector<std::string> events;
  host::HardwareDisplayOptions kopt = dopt;
  kopt.frames = kKnockFrames;
  kopt.on_event = [&](const std::string& line) {
    events.push_back(line);
    if (line.find("display rebuilt") != std::string::npos) rebuilt = true;
  };
  kopt.on_frame = [&](std::int64_t frame, unit::DisplayPipeline& display, const unit::Gaze& gaze) {
    auto psnr = [&]() -> double {
      host::ViewerProbe probe(world, display, card, kopt.desktop_distance_mm, 2);
      auto f = probe.measure(gaze, frame, false);
      if (!f) {
        probe_error = f.error();
        return 0;
      }
      return f->corrected.psnr_db;
    };
    if (!knocked && frame >= knock_start + kKnockAt) {
      vision::Pose p = world.projector(kKnocked).world_to_device;
      const cv::Matx33d turn =
          vision::Pose::fromRodrigues({0, kKnockDeg * CV_PI / 180.0, 0}, {0, 0, 0}).R;
      p.R = turn * p.R;
      p.T = turn * p.T;  // about its own centre: the centre stays
      world.setProjectorPose(kKnocked, p);
      knocked = true;
      psnr_knocked = psnr();
    }
    // The first frame the rebuilt display draws.
    if (rebuilt && recovered_probe_at < 0) {
      recovered_probe_at = frame - knock_start;
      psnr_recovered = psnr();
    }
  };
  auto knock = host::displayOnUnit(**hu, (*sim)->clock(), cal->result.calibration, scan->model,
                                   *tracker, kopt);
  ASSERT_TRUE(knock.has_value()) << knock.error();
  std::printf("%s", knock->markdown.c_str());
  ASSERT_TRUE(probe_error.empty()) << probe_error;
  ASSERT_TRUE(knocked);
  for (const auto& e : events) std::printf("event: %s\n", e.c_str());
  EXPECT_EQ(events, knock->events);
  // Seen and recovered: one drift, of the knocked projector, after the knock.
  ASSERT_EQ(knock->drifts.size(), 1u) << knock->markdown;
  const host::HardwareDriftEvent& d = knock->drifts[0];
  EXPECT_EQ(d.projector, kKnocked);
  EXPECT_GT(d.frame, kKnockAt);
  ASSERT_TRUE(d.recovered) << d.error;
  EXPECT_GE(d.rebuilt_at, d.frame);
  EXPECT_NEAR(d.recovery.rotation_change_deg, kKnockDeg, 0.3);
  // Against the office's truth: the recovered pose is far closer than the one calibrated
  // before the knock.
  const vision::Pose pose_truth = world.projector(kKnocked).world_to_device;
  const double error_knocked_deg = rotationBetweenDeg(calibrated_pose, pose_truth);
  const double error_after_deg = rotationBetweenDeg(
      knock->calibration.projectors[static_cast<std::size_t>(kKnocked)].world_to_device,
      pose_truth);
  const double centre_after_mm =
      cv::norm(knock->calibration.projectors[static_cast<std::size_t>(kKnocked)]
                   .world_to_device.centreOfTarget() -
               pose_truth.centreOfTarget());
  std::printf(
      "knock: pose error %.2f deg before the knock, %.2f after it, %.2f deg (centre %.1f mm) "
      "after autocalibration at frame %lld (display rebuilt at %lld)\n",
      error_before_deg, error_knocked_deg, error_after_deg, centre_after_mm,
      static_cast<long long>(d.frame), static_cast<long long>(d.rebuilt_at));
  EXPECT_GT(error_knocked_deg, 0.8);
  EXPECT_LT(error_after_deg, 0.3);
  EXPECT_LT(centre_after_mm, 20.0);
  // The model took the pose and the viewer's image came back: PSNR from the same eye before
  // the knock (the quiet run's probe), just after it, and on the first frame of the rebuilt
  // display.
  EXPECT_LT(
      rotationBetweenDeg(
          scan->model.calibration().projectors[static_cast<std::size_t>(kKnocked)].world_to_device,
          pose_truth),
      0.3);
  ASSERT_GE(recovered_probe_at, 0);
  std::printf("viewer PSNR %.1f dB before the knock, %.1f after, %.1f on recovery (frame %lld)\n",
              figures->corrected.psnr_db, psnr_knocked, psnr_recovered,
              static_cast<long long>(recovered_probe_at));
  EXPECT_LT(psnr_knocked, figures->corrected.psnr_db - 1.0);
  EXPECT_GE(psnr_recovered, figures->corrected.psnr_db - 1.0);
  // Displaying went on through it all: no frame missing from the hand-off.
  EXPECT_EQ(knock->frames_missing, 0u);
  EXPECT_EQ(knock->present_repeats, 0u);
}

}  // namespace
}  // namespace procam
