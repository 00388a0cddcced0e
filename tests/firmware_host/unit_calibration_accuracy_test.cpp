// Where the calibrate mode's error comes from, measured part by part against the simulated
// office's truth (issue 8): the chessboard corners detected in the rendered white frame against
// the true projection of the board's corners, the decoded projector coordinates against the
// projector pixel that truly lights each camera pixel, and the cameras' lenses fitted from the
// planned poses with perfect corners (what the pose plan alone allows).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include <sys/resource.h>
#include <unistd.h>

#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/unit_description.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_corner_lines.hpp"
#include "vision/decoder.hpp"

namespace procam::unit {
namespace {

std::filesystem::path sourceDir() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}

// The process's CPU time (all threads), for the variants' cost on the shared machine.
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Stats {
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  std::size_t n = 0;
  void add(double dx, double dy) {
    sx += dx;
    sy += dy;
    sxx += dx * dx;
    syy += dy * dy;
    ++n;
  }
  double meanX() const { return n ? sx / static_cast<double>(n) : 0; }
  double meanY() const { return n ? sy / static_cast<double>(n) : 0; }
  double rms() const { return n ? std::sqrt((sxx + syy) / static_cast<double>(n)) : 0; }
};

class CalibrationAccuracy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("procam_calib_acc_" + std::to_string(::getpid()));
    auto inst =
        hw::sim::loadInstallationFile((sourceDir() / "hw/installations/office1998.yaml").string());
    ASSERT_TRUE(inst) << inst.error();
    for (auto& obj : inst->objects)
      if (obj.name == "person") {
        obj.position_mm = obj.path.waypoints[0].position_mm;
        obj.path = {};
      }
    ASSERT_TRUE(addSimChessboard(*inst, board_, dir_));
    auto world = hw::sim::OfficeWorld::create(*inst);
    ASSERT_TRUE(world) << world.error();
    world_ = std::move(*world);
    light_ = std::make_unique<hw::sim::LightTransport>(*world_);
    capture_ = std::make_unique<SimLightPlaneCapture>(*light_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // The board's inner corners as camera c truly sees them at `pose`.
  std::vector<cv::Point2f> trueCorners(int c, const vision::Pose& pose) const {
    std::vector<cv::Point2f> out;
    for (const auto& q : board_.board.objectPoints()) {
      const cv::Point2d px =
          hw::sim::projectToDevice(world_->camera(c), pose.apply({q.x, q.y, q.z}));
      out.emplace_back(static_cast<float>(px.x), static_cast<float>(px.y));
    }
    return out;
  }

  std::filesystem::path dir_;
  SimChessboard board_;
  std::unique_ptr<hw::sim::OfficeWorld> world_;
  std::unique_ptr<hw::sim::LightTransport> light_;
  std::unique_ptr<SimLightPlaneCapture> capture_;
};

// Detection orders corners from either end; pairs it with the truth in the nearer order.
void alignOrder(const std::vector<cv::Point2f>& truth, std::vector<cv::Point2f>& det) {
  if (det.size() != truth.size() || det.empty()) return;
  if (cv::norm(det.front() - truth.front()) > cv::norm(det.back() - truth.front()))
    std::reverse(det.begin(), det.end());
}

// The detector's corners and the line-refined ones (under the true lens, so that only the
// corner method is measured) against the true projection, over the lens poses and the coded
// poses' white frames: no pixel-centre offset (the light transport and OpenCV both put pixel
// centres at integers), and the refinement cuts the error about fourfold. Perfect corners at
// the same poses give the true lenses back exactly: the distortion model matches and the poses
// constrain the principal point; what is left is corner error.
TEST_F(CalibrationAccuracy, DetectedCornersMatchTheTrueProjection) {
  auto lens = planIntrinsicsPoses(*world_, board_);
  ASSERT_FALSE(lens.empty());
  const auto coded = planBoardPoses(*world_, board_);
  for (int p = 0; p < static_cast<int>(coded.size()); ++p)
    for (const auto& pose : coded[static_cast<std::size_t>(p)].board_to_world)
      lens.push_back({pose, 0, p});
  Stats detected, refined;
  std::vector<std::vector<vision::BoardDetection>> perfect(2);
  for (std::size_t i = 0; i < lens.size(); ++i) {
    ASSERT_TRUE(world_->moveObject(board_.object, lens[i].board_to_world));
    const cv::Mat white(world_->projector(lens[i].projector).model.size, CV_8UC1, cv::Scalar(255));
    auto shots = capture_->capturePlanes(lens[i].projector, std::span<const cv::Mat>(&white, 1));
    ASSERT_TRUE(shots) << shots.error();
    for (int c = 0; c < std::min(2, world_->cameraCount()); ++c) {
      const cv::Mat& grey = (*shots)[0][static_cast<std::size_t>(c)];
      auto det = vision::detectBoard(board_.board, grey, "view");
      if (!det.found()) continue;
      const auto truth = trueCorners(c, lens[i].board_to_world);
      alignOrder(truth, det.corners);
      const auto ref =
          vision::refineCornersAlongLines(board_.board, grey, world_->camera(c).model, det.corners);
      for (std::size_t k = 0; k < truth.size(); ++k) {
        detected.add(det.corners[k].x - truth[k].x, det.corners[k].y - truth[k].y);
        refined.add(ref[k].x - truth[k].x, ref[k].y - truth[k].y);
      }
      vision::BoardDetection t;
      t.corners = truth;
      perfect[static_cast<std::size_t>(c)].push_back(t);
    }
  }
  std::printf("detector: bias %+.3f %+.3f px, RMS %.3f px over %zu corners\n", detected.meanX(),
              detected.meanY(), detected.rms(), detected.n);
  std::printf("refined along lines: bias %+.3f %+.3f px, RMS %.3f px\n", refined.meanX(),
              refined.meanY(), refined.rms());
  ASSERT_GT(detected.n, 1000u);
  // Measured: detector bias -0.002 / +0.017 px, RMS 0.167 px; refined RMS 0.045 px.
  EXPECT_LT(std::abs(detected.meanX()), 0.05);
  EXPECT_LT(std::abs(detected.meanY()), 0.05);
  EXPECT_LT(std::abs(refined.meanX()), 0.02);
  EXPECT_LT(std::abs(refined.meanY()), 0.02);
  EXPECT_LT(refined.rms(), 0.07);
  EXPECT_LT(refined.rms(), 0.5 * detected.rms());
  for (int c = 0; c < 2; ++c) {
    const auto& truth = world_->camera(c).model;
    auto cal =
        vision::calibrateCamera(board_.board, perfect[static_cast<std::size_t>(c)], truth.size);
    ASSERT_TRUE(cal) << cal.error();
    EXPECT_LT(std::abs(cal->model.fx() / truth.fx() - 1), 1e-4) << c;
    EXPECT_LT(std::abs(cal->model.fy() / truth.fy() - 1), 1e-4) << c;
    EXPECT_LT(std::hypot(cal->model.cx() - truth.cx(), cal->model.cy() - truth.cy()), 0.05) << c;
  }
}

// The decoded projector coordinates against the projector pixel that truly lights each camera
// pixel, at one planned pose per projector: no offset; with only the two finest bits'
// complements (UnitCalibrationOptions::complement_bits = 2) as many pixels decode, a little
// less exactly.
TEST_F(CalibrationAccuracy, DecodedCodesMatchTheTrueProjectorPixels) {
  const auto poses = planBoardPoses(*world_, board_);
  for (int p = 0; p < world_->projectorCount(); ++p) {
    const auto& plan = poses[static_cast<std::size_t>(p)];
    if (plan.board_to_world.empty()) continue;
    const auto& pd = world_->projector(p);
    auto spec = vision::CodeSpec::make(
        {.proj_width = pd.model.size.width, .proj_height = pd.model.size.height, .step = 2});
    ASSERT_TRUE(spec) << spec.error();
    auto frames = vision::parseLayout("white, black, cols, rows", *spec);
    ASSERT_TRUE(frames) << frames.error();
    const auto planes = vision::renderSequence(*spec, *frames);
    ASSERT_TRUE(world_->moveObject(board_.object, plan.board_to_world[0]));
    auto shots = capture_->capturePlanes(p, planes);
    ASSERT_TRUE(shots) << shots.error();
    for (int c = 0; c < world_->cameraCount(); ++c) {
      std::vector<cv::Mat> per_plane;
      for (auto& s : *shots) per_plane.push_back(s[static_cast<std::size_t>(c)]);
      vision::DecodeOptions dopt;
      dopt.shadow_threshold = 10;
      dopt.subpixel = true;
      // All bits with complements, and (the calibrate mode's default) only the two finest:
      // the same captures, the coarse complements left out.
      std::vector<vision::FrameTag> fewer_tags;
      std::vector<cv::Mat> fewer_planes;
      for (std::size_t k = 0; k < frames->size(); ++k)
        if ((*frames)[k].role != vision::FrameRole::kComplement || (*frames)[k].bit < 2) {
          fewer_tags.push_back((*frames)[k]);
          fewer_planes.push_back(per_plane[k]);
        }
      const cv::Mat truth = light_->trueProjectorPixels(c, p);
      Stats s, few;
      for (int pass = 0; pass < 2; ++pass) {
        auto maps = pass == 0 ? vision::decode(*spec, *frames, per_plane, dopt)
                              : vision::decode(*spec, fewer_tags, fewer_planes, dopt);
        ASSERT_TRUE(maps) << maps.error();
        Stats& st = pass == 0 ? s : few;
        for (int y = 0; y < truth.rows; ++y)
          for (int x = 0; x < truth.cols; ++x) {
            const auto t = truth.at<cv::Vec2f>(y, x);
            const float dc = maps->col.at<float>(y, x), dr = maps->row.at<float>(y, x);
            if (!std::isfinite(t[0]) || !std::isfinite(dc) || !std::isfinite(dr)) continue;
            if (std::abs(dc - t[0]) > 3 || std::abs(dr - t[1]) > 3) continue;  // edge decodes
            st.add(dc - t[0], dr - t[1]);
          }
      }
      std::printf(
          "%s#1 cam %d: %zu px, bias %+.3f %+.3f, RMS %.3f projector px; "
          "2 complements: %zu px, RMS %.3f\n",
          pd.name.c_str(), c, s.n, s.meanX(), s.meanY(), s.rms(), few.n, few.rms());
      if (s.n > 500) {
        EXPECT_GT(few.n, 0.95 * static_cast<double>(s.n)) << pd.name;
        // Measured: 1.02-1.13 times the RMS with every complement (the desk and the north
        // wall), which is why the calibrate mode keeps them all by default.
        EXPECT_LT(few.rms(), 1.2 * s.rms()) << pd.name;
        // Measured: biases within 0.022 projector px (stripe centres at +0.5 for step 2 agree
        // with the light transport's nearest mirror).
        EXPECT_LT(std::abs(s.meanX()), 0.1) << pd.name;
        EXPECT_LT(std::abs(s.meanY()), 0.1) << pd.name;
      }
    }
  }
}

const DeviceError* find(const CalibrationErrorReport& r, const std::string& name) {
  for (const auto& d : r.devices)
    if (d.name == name) return &d;
  return nullptr;
}

// The whole calibrate mode, the pairwise result against the joint refinement of the same
// captures (unit_calibration_refine.hpp), both against the true devices: the second camera's
// pose (issue 4's 0.05 deg; its 0.5 mm is missed narrowly), every projector's pose error at most
// half of the pairwise one, and no device's lens or pose worse.
TEST_F(CalibrationAccuracy, JointRefinementHalvesThePoseErrors) {
  auto unit = hw::loadUnitFile((sourceDir() / "hw/units/default.yaml").string());
  ASSERT_TRUE(unit) << unit.error();
  const auto poses = planBoardPoses(*world_, board_);
  const auto lens = planIntrinsicsPoses(*world_, board_);
  const BoardSession session = simBoardSession(*world_, board_, poses, lens);
  UnitCalibrationOptions opt;
  opt.camera0_world_to_device = surveyedCamera0(*world_);
  auto result = calibrateUnit(*capture_, *unit, session, opt);
  ASSERT_TRUE(result) << result.error();
  ASSERT_TRUE(result->refined) << result->refinement_error;
  UnitCalibrationResult pairwise = *result;
  pairwise.calibration = result->unrefined;
  auto before = compareWithTruth(pairwise, *world_);
  auto after = compareWithTruth(*result, *world_);
  ASSERT_TRUE(before) << before.error();
  ASSERT_TRUE(after) << after.error();
  std::printf("pairwise:\n%s\njoint refinement:\n%s\n", before->markdown().c_str(),
              after->markdown().c_str());
  for (const auto& d : result->refinement.camera_reports)
    std::printf(
        "%s: %d views, %zu corners, %zu codes, sigma %.2f mm %.4f deg, corners only "
        "%.2f mm %.4f deg\n",
        d.name.c_str(), d.views, d.corners, d.codes, d.sigma_position_mm, d.sigma_rotation_deg,
        d.sigma_position_corners_only_mm, d.sigma_rotation_corners_only_deg);
  for (const auto& d : result->refinement.projector_reports)
    std::printf(
        "%s: %d views, %zu codes, RMS %.3f px, sigma %.2f mm (%.2f along its axis) %.4f "
        "deg\n",
        d.name.c_str(), d.views, d.codes, d.rms_px, d.sigma_position_mm, d.sigma_depth_mm,
        d.sigma_rotation_deg);

  const DeviceError* right = find(*after, "cam_right");
  ASSERT_TRUE(right && right->calibrated);
  // Issue 4's 0.5 mm is at the noise floor: the refinement's own 1-sigma for it is 0.44 mm.
  // Published for these captures (docs/unit_calibration.md) 0.45 mm, 0.031 deg (2.47 mm pairwise),
  // 0.50 mm in procamd's job; held at 1.5 times, as issue 21 holds a published error.
  EXPECT_LE(right->position_mm, 1.5 * 0.45);
  EXPECT_LE(right->rotation_deg, 1.5 * 0.031);
  int projectors = 0;
  for (const auto& b : before->devices) {
    const DeviceError* a = find(*after, b.name);
    ASSERT_TRUE(a) << b.name;
    ASSERT_EQ(a->calibrated, b.calibrated) << b.name;
    if (!b.calibrated) continue;
    // No device worse (a hundredth of a pixel, a micron and a millidegree of slack for the
    // surveyed camera's exact zeros and figures already at the truth).
    EXPECT_LE(a->focalPct(), b.focalPct() + 0.01) << b.name;
    EXPECT_LE(a->principal_px, b.principal_px + 0.01) << b.name;
    EXPECT_LE(a->position_mm, b.position_mm + 1e-3) << b.name;
    EXPECT_LE(a->rotation_deg, b.rotation_deg + 1e-3) << b.name;
    if (!b.projector) continue;
    ++projectors;
    EXPECT_LE(a->position_mm, 0.5 * b.position_mm) << b.name;
    EXPECT_LE(a->rotation_deg, 0.5 * b.rotation_deg) << b.name;
  }
  EXPECT_GE(projectors, 4);

  // The choices, measured on the same captures (printed, for docs/unit_calibration.md).
  struct Variant {
    const char* name;
    vision::BundleOptions o;
  };
  std::vector<Variant> variants;
  auto add = [&](const char* name, auto set) {
    Variant v{name, opt.refinement};
    set(v.o);
    variants.push_back(v);
  };
  add("default", [](vision::BundleOptions&) {});
  add("code stride 8", [](vision::BundleOptions& o) { o.code_stride = 8; });
  add("code stride 16", [](vision::BundleOptions& o) { o.code_stride = 16; });
  add("projector all 5 terms", [](vision::BundleOptions& o) { o.projector_distortion = 5; });
  add("projector k1 only", [](vision::BundleOptions& o) { o.projector_distortion = 1; });
  add("camera lenses held", [](vision::BundleOptions& o) { o.refine_camera_intrinsics = false; });
  add("noise not re-estimated", [](vision::BundleOptions& o) { o.estimate_noise = false; });
  for (const auto& v : variants) {
    const double t0 = cpuSeconds();
    const auto w0 = std::chrono::steady_clock::now();
    auto r = vision::refineUnitBundle(result->refinement_problem, v.o);
    const double t = cpuSeconds() - t0;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    ASSERT_TRUE(r) << v.name << ": " << r.error();
    UnitCalibrationResult alt = *result;
    applyRefinement(std::move(*r), alt);
    auto e = compareWithTruth(alt, *world_);
    ASSERT_TRUE(e) << e.error();
    std::printf("variant %-24s %5.1f s CPU %5.2f s wall, %3d it:", v.name, t, wall,
                alt.refinement.iterations);
    for (const auto& d : e->devices)
      if (d.calibrated && d.name != "cam_left")
        std::printf(" %s %.2f px %.2f mm %.3f deg;", d.name.c_str(), d.principal_px, d.position_mm,
                    d.rotation_deg);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace procam::unit
