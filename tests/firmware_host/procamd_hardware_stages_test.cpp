// Hardware mode's stages end to end in the simulated office: the office's protocol-level devices
// behind HardwareDevices (unit/sim_unit_devices.hpp), opened by HardwareUnit through the real
// drivers, and on it the stages procamd runs without --simulate (host/hardware_stages.hpp,
// host/hardware_display.hpp): calibrate with the simulated technician's board session, scan into
// the surface model with that calibration, display the test card through the scanout threads.
// Checked against the office's truth: device poses, the model's depth on the walls, and what
// the viewer sees (the frames that reached the office, and the viewer probe's PSNR).
//
// Runtime: two of the five projectors (wall_north and wall_east) are calibrated, with three board
// views each (about 100 s on the 2-vCPU VM), and the display runs 240 frames; the rest stay
// dark. (With three views the desk projector's board is seen in only two: it needs more.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "firmware_host/host/hardware_display.hpp"
#include "firmware_host/host/hardware_stages.hpp"
#include "firmware_host/host/test_card.hpp"
#include "firmware_host/host/viewer_probe.hpp"
#include "firmware_host/unit/calibration_board_poses.hpp"
#include "firmware_host/unit/depth_truth.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "firmware_host/unit/sim_calibration.hpp"
#include "firmware_host/unit/sim_calibration_board.hpp"
#include "firmware_host/unit/sim_unit.hpp"
#include "firmware_host/unit/sim_unit_devices.hpp"
#include "firmware_host/unit/tracker_fixed.hpp"
#include "firmware_host/unit/viewer_metrics.hpp"
#include "hw/sim/installation.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

const cv::Vec3d kLookAt(1524, 3048, 1200);  // the north wall above the desk (job_display.cpp)
const cv::Vec3d kViewer(1500, 1500, 1200);  // office1998.yaml's viewer.position_m
constexpr std::int64_t kFrames = 240;
constexpr std::int64_t kProbeAt = 150;  // frames into the display run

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
  // Every calibrated projector got a frame every frame; none was repeated for want of one.
  EXPECT_GE(after.presents - before.presents,
            static_cast<std::uint64_t>(kFrames - 2) * desc.projectors.size());
  EXPECT_EQ(after.present_repeats, before.present_repeats);
  EXPECT_GT(shown->sets_decoded, 0u);

  // What the display pipeline makes is close to the desired image for this viewer...
  ASSERT_TRUE(probe_error.empty()) << probe_error;
  ASSERT_TRUE(figures.has_value());
  std::printf("viewer probe at frame %lld: corrected PSNR %.1f dB over %zu pixels\n",
              static_cast<long long>(probed_frame - start), figures->corrected.psnr_db,
              figures->corrected.pixels);
  EXPECT_GE(figures->corrected.psnr_db, 25.0);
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
}

}  // namespace
}  // namespace procam
