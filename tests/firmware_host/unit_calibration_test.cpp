// procamd's calibrate mode on the shipped simulated office (issue 8): the chessboard held at the
// planned poses, structured light through SimLightPlaneCapture, calibrateUnit, and the errors
// against the simulation's true devices. The calibration runs once for the suite (tens of
// seconds); each test checks one part of its result.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <sys/resource.h>
#include <unistd.h>
#include <memory>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/unit_description.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam::unit {
namespace {

std::filesystem::path sourceDir() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}

struct Office {
  std::filesystem::path dir;
  SimChessboard board;
  hw::UnitDescription unit;
  std::unique_ptr<hw::sim::OfficeWorld> world;
  std::unique_ptr<hw::sim::LightTransport> light;
  std::vector<ProjectorBoardPoses> poses;
  std::vector<IntrinsicsBoardPose> lens_poses;
  std::expected<UnitCalibrationResult, std::string> result = std::unexpected("not run");
  CalibrationErrorReport report;
  double seconds = 0, cpu_seconds = 0;
  std::string error;  // set up failure
};

Office* office = nullptr;

// Issue 21: a published error is held at most 1.5 times over. The figures are
// docs/unit_calibration.md's for this run (the same to the printed digit with 1, 2 or 8 OpenCV
// threads); a range over several devices is held at 1.5 times its top.
constexpr double kMargin = 1.5;

// The process's CPU time: on the shared build machine wall time mostly measures the others.
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

class UnitCalibrationSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, even into a file
    office = new Office;
    Office& o = *office;
    o.dir = std::filesystem::temp_directory_path() / ("procam_calib_" + std::to_string(::getpid()));
    auto unit = hw::loadUnitFile((sourceDir() / "hw/units/default.yaml").string());
    auto inst =
        hw::sim::loadInstallationFile((sourceDir() / "hw/installations/office1998.yaml").string());
    if (!unit || !inst) {
      o.error = unit ? inst.error() : unit.error();
      return;
    }
    o.unit = *unit;
    // The technician asks the person to stand still by the south wall while calibrating.
    for (auto& obj : inst->objects)
      if (obj.name == "person") {
        obj.position_mm = obj.path.waypoints[0].position_mm;
        obj.path = {};
      }
    if (auto r = addSimChessboard(*inst, o.board, o.dir); !r) {
      o.error = r.error();
      return;
    }
    auto world = hw::sim::OfficeWorld::create(*inst);
    if (!world) {
      o.error = world.error();
      return;
    }
    o.world = std::move(*world);
    o.light = std::make_unique<hw::sim::LightTransport>(*o.world);
    SimLightPlaneCapture capture(*o.light);

    sched::MonotonicClock clock;
    const auto t0 = clock.now();
    const double cpu0 = cpuSeconds();
    o.poses = planBoardPoses(*o.world, o.board);
    o.lens_poses = planIntrinsicsPoses(*o.world, o.board);
    const BoardSession session = simBoardSession(*o.world, o.board, o.poses, o.lens_poses);
    UnitCalibrationOptions opt;
    opt.camera0_world_to_device = surveyedCamera0(*o.world);
    opt.progress = [cpu0](const std::string& line) {
      std::printf("calibrate [%.1f s CPU]: %s\n", cpuSeconds() - cpu0, line.c_str());
    };
    o.result = calibrateUnit(capture, o.unit, session, opt);
    o.seconds = std::chrono::duration<double>(clock.now() - t0).count();
    o.cpu_seconds = cpuSeconds() - cpu0;
    if (!o.result) return;
    auto report = compareWithTruth(*o.result, *o.world);
    if (!report) {
      o.error = report.error();
      return;
    }
    o.report = *report;
    std::printf("%s\ncalibration: %d planes captured, %.1f s wall, %.1f s CPU (all threads)\n",
                o.report.markdown().c_str(), o.result->captures, o.seconds, o.cpu_seconds);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(office->dir, ec);
    delete office;
    office = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(office->error.empty()) << office->error;
    ASSERT_TRUE(office->result) << office->result.error();
  }
  const DeviceError& device(const std::string& name) {
    for (const auto& d : office->report.devices)
      if (d.name == name) return d;
    throw std::runtime_error("no device " + name);
  }
};

TEST_F(UnitCalibrationSim, CamerasMatchTheTrueLenses) {
  for (const char* name : {"cam_left", "cam_right"}) {
    const DeviceError& d = device(name);
    ASSERT_TRUE(d.calibrated) << name << ": " << d.detail;
    // Published after the joint refinement: focal 0.006-0.026 %, principal point 0.19-0.39 px,
    // RMS 0.040-0.042 px.
    EXPECT_LE(d.focalPct(), kMargin * 0.026) << name;
    EXPECT_LE(d.principal_px, kMargin * 0.39) << name;
    EXPECT_LE(d.rms_px, kMargin * 0.042) << name;
  }
}

TEST_F(UnitCalibrationSim, SecondCameraPoseThroughSharedBoards) {
  const DeviceError& d = device("cam_right");
  ASSERT_TRUE(d.calibrated) << d.detail;
  // Published 0.45 mm, 0.031 deg after the joint refinement (2.47 mm, 0.064 deg pairwise, through
  // cv::stereoCalibrate; 15.9 mm, 0.62 deg before that).
  EXPECT_LE(d.position_mm, kMargin * 0.45);
  EXPECT_LE(d.rotation_deg, kMargin * 0.031);
  // Camera 0 is the surveyed anchor: its pose is the survey's, exactly.
  EXPECT_LT(device("cam_left").position_mm, 1e-9);
}

TEST_F(UnitCalibrationSim, ProjectorsTheCamerasSeeAreCalibrated) {
  int calibrated = 0;
  for (const auto& d : office->report.devices) {
    if (!d.projector) continue;
    if (!d.calibrated) {
      EXPECT_FALSE(d.detail.empty()) << d.name << " is not calibrated and says not why";
      continue;
    }
    ++calibrated;
    // Published after the joint refinement: focal 0.004-0.047 %, principal point 0.14-0.49 px,
    // position 0.31-0.92 mm, rotation 0.015-0.041 deg (pairwise: 0.98-14.6 mm, 0.06-0.26 deg;
    // before the corner refinement 3-21 mm, 0.34 deg).
    EXPECT_LE(d.focalPct(), kMargin * 0.047) << d.name;
    EXPECT_LE(d.principal_px, kMargin * 0.49) << d.name;
    EXPECT_LE(d.position_mm, kMargin * 0.92) << d.name;
    EXPECT_LE(d.rotation_deg, kMargin * 0.041) << d.name;
  }
  // The north wall and desk projectors light the cameras' main view.
  EXPECT_TRUE(device("wall_north").calibrated) << device("wall_north").detail;
  EXPECT_TRUE(device("desk").calibrated) << device("desk").detail;
  EXPECT_GE(calibrated, 2);
}

TEST_F(UnitCalibrationSim, ResultRoundTripsThroughYaml) {
  const auto path = office->dir / "unit_calibration.yaml";
  ASSERT_TRUE(writeUnitCalibration(path, office->result->calibration, office->unit.name));
  auto back = readUnitCalibration(path);
  ASSERT_TRUE(back) << back.error();
  const UnitCalibration& a = office->result->calibration;
  ASSERT_EQ(back->cameras.size(), a.cameras.size());
  ASSERT_EQ(back->projectors.size(), a.projectors.size());
  for (int c = 0; c < static_cast<int>(a.cameras.size()); ++c)
    for (int p = 0; p < static_cast<int>(a.projectors.size()); ++p) {
      if (!a.cameras[c].calibrated || !a.projectors[p].calibrated) continue;
      const auto r0 = a.rig(c, p), r1 = back->rig(c, p);
      EXPECT_LT(cv::norm(r0.cam_to_proj.T - r1.cam_to_proj.T), 1e-9);
      EXPECT_LT(vision::rotationDifferenceDeg(r0.cam_to_proj.R, r1.cam_to_proj.R), 1e-9);
    }
}

}  // namespace
}  // namespace procam::unit
