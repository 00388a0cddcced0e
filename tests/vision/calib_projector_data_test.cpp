// Projector calibration and plane triangulation on the shared sample (label data), decoded with
// the project's decoder (vision/decoder.hpp). The sample's code value c is projector coordinate 2c
// (two-pixel stripes, see the sample's README): a 2048x1536 code with step 2, 10 bits per axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "tests/support/test_paths.hpp"
#include "tests/vision/calib_sample.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_io.hpp"
#include "vision/calib_projector.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::vision {
namespace {

constexpr int kPoses = test::kSamplePoses;
const cv::Size kProj = test::kSampleProjector;
using test::loadSample;
using test::planeRms;
using test::Sample;

// Issue 21: a published error figure is held at most 1.5 times over, so a regression shows long
// before it doubles. The figures are docs/calibration.md's, per decoding (integer, sub-pixel).
constexpr double kMargin = 1.5;
struct PublishedRms {
  double camera_px, projector_px, joint_px;
};
constexpr PublishedRms kPublishedRms[2] = {{0.299, 0.767, 0.762}, {0.299, 0.244, 0.262}};
// "The camera agrees with the shipped calibration within 0.3% in focal length."
constexpr double kCameraFocalFraction = 0.003;
// The plate tables (mm, capture_0..4): the shipped calibration, integer and sub-pixel decoding, and
// about a quadric (sub-pixel); procam's own calibration without the pose (sub-pixel).
constexpr double kShippedPlaneMm[2][kPoses] = {{3.34, 1.21, 2.02, 3.14, 2.29},
                                               {1.98, 0.74, 1.27, 2.08, 1.04}};
constexpr double kShippedQuadricMm[kPoses] = {0.76, 0.55, 0.58, 0.65, 0.58};
constexpr double kHeldOutPlaneMm[kPoses] = {0.81, 0.65, 0.65, 0.68, 0.81};
// "gross decoding errors > 10 mm dropped: at most 0.05%", of every plate in both tables.
constexpr double kOutlierFraction = 0.0005;

void compareWithShipped(const ProCamRig& got, const ProCamRig& ref) {
  auto line = [](const char* what, const CameraModel& g, const CameraModel& r) {
    std::printf(
        "%s fx %.1f (shipped %.1f, %+.2f%%) fy %.1f (%.1f, %+.2f%%) cx %.1f (%.1f) cy %.1f "
        "(%.1f)\n",
        what, g.fx(), r.fx(), 100 * (g.fx() / r.fx() - 1), g.fy(), r.fy(),
        100 * (g.fy() / r.fy() - 1), g.cx(), r.cx(), g.cy(), r.cy());
  };
  line("camera   ", got.camera, ref.camera);
  line("projector", got.projector, ref.projector);
  std::printf("pose: T (%.1f %.1f %.1f) shipped (%.1f %.1f %.1f); rotation differs by %.3f deg\n",
              got.cam_to_proj.T[0], got.cam_to_proj.T[1], got.cam_to_proj.T[2],
              ref.cam_to_proj.T[0], ref.cam_to_proj.T[1], ref.cam_to_proj.T[2],
              rotationDifferenceDeg(got.cam_to_proj.R, ref.cam_to_proj.R));
}

TEST(CalibProjectorData, SampleProjectorCalibration) {
  const auto loaded = loadSample();
  ASSERT_TRUE(loaded) << loaded.error();
  const Sample* s = *loaded;
  PROCAM_SKIP_WITHOUT(s, "no ../shared/datasets/procam-calibration-sample");
  auto shipped = readRigCalibration(s->root / "calibration_result.xml");
  ASSERT_TRUE(shipped) << shipped.error();
  for (int sub = 0; sub < 2; ++sub) {
    const auto* decoded = sub ? &s->subpixel : &s->integer;
    auto pc = calibrateProCam(s->board, s->camera, *decoded, kProj);
    ASSERT_TRUE(pc) << pc.error();
    const ProCamRig& r = pc->rig;
    std::printf(
        "%s decoding: camera rms %.4f, projector rms %.4f, joint rms %.4f (camera %.4f, "
        "projector %.4f, %d iterations)\n",
        decoded == &s->integer ? "integer" : "sub-pixel", r.camera_rms_px, r.projector_rms_px,
        r.joint_rms_px, pc->joint_camera_rms_px, pc->joint_projector_rms_px, pc->joint_iterations);
    for (const auto& v : pc->views)
      std::printf("  %s: %zu points, camera %.4f px, projector %.4f px\n", v.name.c_str(),
                  v.dense_points, v.camera_rms_px, v.projector_rms_px);
    compareWithShipped(r, *shipped);
    const PublishedRms& published = kPublishedRms[sub];
    EXPECT_LE(r.camera_rms_px, kMargin * published.camera_px);
    EXPECT_LE(r.projector_rms_px, kMargin * published.projector_px);
    EXPECT_LE(r.joint_rms_px, kMargin * published.joint_px);
    EXPECT_LE(pc->joint_camera_rms_px, 0.5);
    const CameraModel& cam = shipped->camera;
    EXPECT_NEAR(r.camera.fx(), cam.fx(), kMargin * kCameraFocalFraction * cam.fx());
    EXPECT_NEAR(r.camera.fy(), cam.fy(), kMargin * kCameraFocalFraction * cam.fy());
    // The projector is not held to the shipped file: docs/calibration.md finds that file the worse
    // description of the rig (4.4 % and 2.7 % apart); 5 % only catches a calibration gone astray.
    const CameraModel& proj = shipped->projector;
    EXPECT_NEAR(r.projector.fx(), proj.fx(), 0.05 * proj.fx());
    EXPECT_NEAR(r.projector.fy(), proj.fy(), 0.05 * proj.fy());
  }
}

// The plate of view v triangulated through `table`: plane RMS (mm) and the fraction of gross
// outliers dropped. The plate is the printed board, found from the camera's own board pose.
double plateRms(const Sample& s, const TriangulationTable& table, const DecodedView& dv, int v,
                double* dropped, std::size_t* count, double* quadric_rms = nullptr) {
  cv::Mat points;
  EXPECT_TRUE(table.triangulate(dv.col, dv.row, TriangulationAxis::kBoth, points));
  ProjectorCalibrationOptions opt;
  opt.sample_stride = 2;
  const auto dense =
      denseCorrespondences(s.camera.model, s.camera.views[v].board_to_device, s.board, dv, opt);
  std::vector<cv::Vec3d> pts;
  for (const auto& px : dense.camera_px) {
    const cv::Vec3f p = points.at<cv::Vec3f>(int(px.y), int(px.x));
    if (std::isfinite(p[2])) pts.emplace_back(p[0], p[1], p[2]);
  }
  *count = pts.size();
  if (pts.size() < 1000) return std::numeric_limits<double>::infinity();
  return planeRms(pts, dropped, quadric_rms);
}

TEST(CalibProjectorData, PlatesArePlanesWithShippedCalibration) {
  const auto loaded = loadSample();
  ASSERT_TRUE(loaded) << loaded.error();
  const Sample* s = *loaded;
  PROCAM_SKIP_WITHOUT(s, "no ../shared/datasets/procam-calibration-sample");
  auto shipped = readRigCalibration(s->root / "calibration_result.xml");
  ASSERT_TRUE(shipped) << shipped.error();
  ProCamRig rig = *shipped;
  rig.projector.size = kProj;  // this layout does not store it
  auto table = TriangulationTable::build(rig);
  ASSERT_TRUE(table) << table.error();
  for (int v : s->camera.usedViews()) {
    double rms[2], dropped[2], quadric[2];
    std::size_t n[2];
    for (int sub = 0; sub < 2; ++sub) {
      // The shipped calibration was made with projector coordinate 2c for code c (the
      // stripe's first pixel, docs/decoding.md); procam decodes to the stripe centre, 2c + 0.5.
      // Triangulating with that calibration needs its convention.
      DecodedView dv = (sub ? s->subpixel : s->integer)[static_cast<std::size_t>(v)];
      dv.col = dv.col - 0.5;
      dv.row = dv.row - 0.5;
      rms[sub] = plateRms(*s, *table, dv, v, &dropped[sub], &n[sub], &quadric[sub]);
      std::printf(
          "shipped calibration, %s %s: plane rms %.3f mm over %zu points (%.3f%% gross "
          "outliers dropped); about a quadric %.3f mm\n",
          sub ? "sub-pixel" : "integer  ", dv.name.c_str(), rms[sub], n[sub], 100 * dropped[sub],
          quadric[sub]);
      EXPECT_LE(dropped[sub], kMargin * kOutlierFraction) << dv.name;
      EXPECT_LE(rms[sub], kMargin * kShippedPlaneMm[sub][v]) << dv.name;
    }
    EXPECT_LE(quadric[1], kMargin * kShippedQuadricMm[v]) << v;
    EXPECT_LE(rms[0], 3.5) << v;
    // The shipped calibration itself limits the sub-pixel result (see docs/calibration.md: two
    // poses stay near 2 mm with it, under 1 mm with procam's own calibration); sub-pixel decoding
    // must still beat integer decoding on every plate.
    EXPECT_LT(rms[1], rms[0]) << v;
  }
}

// Leave one pose out: calibrate from the other four (sub-pixel decoding), then the held-out plate
// must be a plane within 1.5 mm (the goal docs/calibration.md names) and within 1.5x its published
// figure. Out-of-sample, so the calibration cannot have fitted that plate.
TEST(CalibProjectorData, HeldOutPlatesArePlanesWithOwnCalibration) {
  const auto loaded = loadSample();
  ASSERT_TRUE(loaded) << loaded.error();
  const Sample* s = *loaded;
  PROCAM_SKIP_WITHOUT(s, "no ../shared/datasets/procam-calibration-sample");
  for (int held = 0; held < kPoses; ++held) {
    std::vector<BoardDetection> det;
    std::vector<DecodedView> decoded;
    for (int v = 0; v < kPoses; ++v) {
      if (v == held) continue;
      det.push_back({s->camera.views[v].name, s->camera.views[v].corners, ""});
      decoded.push_back(s->subpixel[static_cast<std::size_t>(v)]);
    }
    auto cam = calibrateCamera(s->board, det, s->camera.model.size);
    ASSERT_TRUE(cam) << cam.error();
    auto pc = calibrateProCam(s->board, *cam, decoded, kProj);
    ASSERT_TRUE(pc) << pc.error();
    auto table = TriangulationTable::build(pc->rig);
    ASSERT_TRUE(table) << table.error();
    double dropped = 0;
    std::size_t n = 0;
    const double rms =
        plateRms(*s, *table, s->subpixel[static_cast<std::size_t>(held)], held, &dropped, &n);
    std::printf(
        "own calibration without pose %d (joint rms %.3f px): held-out plate rms %.3f mm "
        "over %zu points (%.3f%% gross outliers dropped)\n",
        held, pc->rig.joint_rms_px, rms, n, 100 * dropped);
    EXPECT_LE(rms, 1.5) << held;
    EXPECT_LE(rms, kMargin * kHeldOutPlaneMm[held]) << held;
    EXPECT_LE(dropped, kMargin * kOutlierFraction) << held;
  }
}

}  // namespace
}  // namespace procam::vision
