// The unit's display-surface model on the shipped 1998 office (person held still), measured
// against the simulation's ground truth: depth accuracy per surface after a full scan, the board
// moved 100 mm along the desk (change detection and sparse update), and a projector and a camera
// turned by 1 degree (drift detection and board-free autocalibration).
//
// Bounds: docs/surface_model_runtime.md publishes the figures (and their reasoning) and these
// tests hold them at issue 21's rule (docs/figures.md): an error figure at most 1.5x over, a
// count or a fraction within a stated tolerance. Sub-pixel codes leave ~0.1-0.2 projector px of
// noise (~0.15-0.3 mrad); over the 1-1.3 m camera-projector baselines at 2.5-3.5 m that is 1-3 mm
// of depth along the camera ray, worst on the far north wall seen obliquely (a moire of the
// sub-pixel coordinate's periodic error against the camera grid, visible in the false-colour
// images). Pixels on depth edges are judged apart (depth_truth.hpp): a defocused pixel straddling
// two surfaces has no one depth. The captures' noise follows their frames, so every scan has fixed
// frames (Office::scan) and the figures do not depend on the order the tests run in.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "firmware_host/surface_model/autocalibration.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/scene.hpp"
#include "tests/firmware_host/office_scan.hpp"
#include "vision/ply_io.hpp"

namespace procam::unit {
namespace {

using test::Office;

// Models of two projectors (wall_north and the desk) in these tests: after the board's update,
// after each recovery, the part redone and the mixed set's kept codes. Published as ranges over
// those cases and held at 1.5x their top: the whole view 1.42-1.95 mm RMS, p99 4.45-7.64 mm; the
// walls and the board up to 2.50 mm RMS (held at 3.5 mm, tighter than 1.5x), p99 8.80 mm, |mean|
// 0.22 mm; coverage 0.49-0.51, held within 0.01 of the low end.
constexpr double kWallRmsMm = 3.5, kWallP99Mm = 1.5 * 8.80, kBiasMm = 1.5 * 0.22;
constexpr double kAllRmsMm = 1.5 * 1.95, kAllP99Mm = 1.5 * 7.64;
constexpr double kTwoProjectorCoverage = 0.49 - 0.01;

// Counts and fractions of a deterministic simulation: held within 1 % of the published count.
void expectCount(double measured, double published, const std::string& what) {
  EXPECT_NEAR(measured, published, 0.01 * published) << what;
}

// One surface as one camera's five-projector model has it: the page's first table. Each is held
// at 1.5x its own RMS and p99, its pixels within 1 %; every |mean| at 1.5x the table's largest.
struct SurfaceFigure {
  const char* camera;
  const char* surface;
  double pixels, rms_mm, p99_mm;
};
constexpr SurfaceFigure kStaticFigures[] = {
    {"cam_left", "board.face", 10173, 1.47, 3.75},
    {"cam_left", "desk.top", 15383, 1.67, 4.34},
    {"cam_left", "person.head", 3348, 0.31, 0.92},
    {"cam_left", "person.torso", 778, 0.19, 0.48},
    {"cam_left", "poster.print", 7724, 0.83, 2.23},
    {"cam_left", "room.floor", 43814, 1.09, 3.39},
    {"cam_left", "room.wall_east", 46587, 2.00, 5.66},
    {"cam_left", "room.wall_north", 75715, 2.31, 8.13},
    {"cam_left", "room.wall_west", 17584, 1.39, 3.63},
    {"cam_right", "board.face", 10378, 1.40, 3.57},
    {"cam_right", "desk.top", 15693, 1.68, 4.39},
    {"cam_right", "person.torso", 5101, 0.42, 1.27},
    {"cam_right", "poster.print", 942, 1.52, 4.74},
    {"cam_right", "room.floor", 44959, 1.04, 3.29},
    {"cam_right", "room.wall_east", 25333, 1.21, 3.50},
    {"cam_right", "room.wall_north", 77532, 2.32, 8.34},
    {"cam_right", "room.wall_west", 41622, 2.10, 5.62},
};
constexpr double kStaticMaxBiasMm = 0.21;  // cam_right's poster
// The whole view (off edges) per camera: coverage (held within 0.01), RMS and p99 (at 1.5x).
struct ViewFigure {
  const char* camera;
  double coverage, rms_mm, p99_mm;
};
constexpr ViewFigure kStaticViews[] = {{"cam_left", 0.737, 1.84, 6.36},
                                       {"cam_right", 0.737, 1.84, 6.50}};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void printReport(const DepthErrorReport& r) {
  std::printf("%s: coverage %.3f, all RMS %.2f p99 %.2f mm over %zu px\n", r.camera.c_str(),
              r.coverage(), r.all.rms_mm, r.all.p99_mm, r.all.pixels);
  for (const auto& s : r.surfaces)
    std::printf("  %-18s %7zu px  mean %6.2f  RMS %6.2f  p99 %6.2f mm\n", s.surface.c_str(),
                s.pixels, s.mean_mm, s.rms_mm, s.p99_mm);
}

// The two-projector bounds: every wall and the board, and the whole view.
void expectStaticBounds(const DepthErrorReport& r, double min_coverage) {
  EXPECT_GE(r.coverage(), min_coverage) << r.camera;
  EXPECT_LT(r.all.rms_mm, kAllRmsMm) << r.camera;
  EXPECT_LT(r.all.p99_mm, kAllP99Mm) << r.camera;
  int walls = 0;
  for (const auto& s : r.surfaces) {
    if (s.surface.rfind("room.wall", 0) == 0 || s.surface == "board.face") {
      ++walls;
      EXPECT_LT(s.rms_mm, kWallRmsMm) << r.camera << " " << s.surface;
      EXPECT_LT(s.p99_mm, kWallP99Mm) << r.camera << " " << s.surface;
      EXPECT_LT(std::abs(s.mean_mm), kBiasMm) << r.camera << " " << s.surface << ": biased";
    }
  }
  EXPECT_GE(walls, 2) << r.camera << ": expected walls and the board in view";
}

// The five-projector model against the page's table: every surface the report has is published
// and every published one is in the report.
void expectStaticFigures(const DepthErrorReport& r) {
  std::size_t published = 0;
  for (const auto& f : kStaticFigures) published += r.camera == f.camera;
  EXPECT_EQ(r.surfaces.size(), published) << r.camera << ": surfaces not as published";
  for (const auto& s : r.surfaces) {
    const std::string what = r.camera + " " + s.surface;
    const SurfaceFigure* f = nullptr;
    for (const auto& g : kStaticFigures)
      if (r.camera == g.camera && s.surface == g.surface) f = &g;
    if (!f) {
      ADD_FAILURE() << what << ": not in docs/surface_model_runtime.md's table";
      continue;
    }
    expectCount(static_cast<double>(s.pixels), f->pixels, what + " pixels");
    EXPECT_LE(s.rms_mm, 1.5 * f->rms_mm) << what << ": published " << f->rms_mm;
    EXPECT_LE(s.p99_mm, 1.5 * f->p99_mm) << what << ": published " << f->p99_mm;
    EXPECT_LE(std::abs(s.mean_mm), 1.5 * kStaticMaxBiasMm) << what << ": biased";
  }
  const ViewFigure* v = nullptr;
  for (const auto& g : kStaticViews)
    if (r.camera == g.camera) v = &g;
  ASSERT_NE(v, nullptr) << r.camera;
  EXPECT_NEAR(r.coverage(), v->coverage, 0.01) << r.camera;
  EXPECT_LE(r.all.rms_mm, 1.5 * v->rms_mm) << r.camera << ": published " << v->rms_mm;
  EXPECT_LE(r.all.p99_mm, 1.5 * v->p99_mm) << r.camera << ": published " << v->p99_mm;
}

// Where each scan's captures start (see Office::scan); every scan of the projector turned by
// 1 degree shares its frames, so the tests of that turn see the same codes.
constexpr std::int64_t kBaseFrame = 1, kStaticFrame = 1001, kBoardFrame = 2001,
                       kTurnedProjectorFrame = 3001, kTurnedCameraFrame = 4001;

// One office for every test, with the scan of the two projectors that light the desk and the
// board (captures are the cost of this test); each test puts back what it moved.
class SurfaceModelOffice : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    office_ = std::make_unique<Office>(Office::make());
    north_ = office_->world->projectorIndex("wall_north");
    desk_ = office_->world->projectorIndex("desk");
    const auto t0 = std::chrono::steady_clock::now();
    base_ = office_->scan({north_, desk_}, kBaseFrame);
    std::printf("scan of 2 projectors: %.1f s\n", secondsSince(t0));
  }
  static void TearDownTestSuite() { office_.reset(); }

  static std::unique_ptr<Office> office_;
  static std::vector<CodeMaps> base_;
  static int north_, desk_;
};
std::unique_ptr<Office> SurfaceModelOffice::office_;
std::vector<CodeMaps> SurfaceModelOffice::base_;
int SurfaceModelOffice::north_ = -1, SurfaceModelOffice::desk_ = -1;

// Restores a device pose or the board when a test ends, however it ends.
struct Restore {
  std::function<void()> undo;
  ~Restore() { undo(); }
};

// Two projectors light the desk, the board, the north wall and the floor: about half of what
// the cameras see (kTwoProjectorCoverage above).

TEST_F(SurfaceModelOffice, StaticScanMeetsDepthBoundsAndPublishesAMesh) {
  Office& office = *office_;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<int> rest;
  for (int p : office.allProjectors())
    if (p != north_ && p != desk_) rest.push_back(p);
  auto maps = office.scan(rest, kStaticFrame);
  maps.insert(maps.end(), base_.begin(), base_.end());
  std::printf("scan of %zu more projectors: %.1f s\n", rest.size(), secondsSince(t0));
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  EXPECT_EQ(model->surface(), nullptr);
  t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(model->build(maps));
  std::printf("build: %.2f s\n", secondsSince(t0));

  const auto surface = model->surface();
  ASSERT_NE(surface, nullptr);
  EXPECT_EQ(surface->version, 1u);
  ASSERT_EQ(surface->per_camera.size(), 2u);
  std::size_t points = 0, triangles = 0;
  for (const auto& s : surface->per_camera) {
    std::printf("mesh: %zu points (%zu features) -> %zu vertices, %zu triangles, max dev %.2f mm\n",
                s.points_in, s.feature_points, s.vertices_out, s.triangles_out, s.max_deviation_mm);
    EXPECT_LE(s.max_deviation_mm, model->options().simplify.epsilon_mm + 1e-3);
    points += s.points_in;
    triangles += s.triangles_out;
  }
  EXPECT_EQ(surface->mesh.triangleCount(), surface->triangles.faces.size());
  EXPECT_GT(surface->mesh.triangleCount(), 100u);
  // Published: 265,031 points -> 57,849 vertices (78 % removed), 93,991 triangles; the 1998
  // system's 80-90 % is not reached (docs/surface_model_runtime.md says why). The points are a
  // count (within 1 %); the vertices are held at 30 % of the points (tighter than 1.5x, 33 %), the
  // triangles at 1.5x.
  expectCount(static_cast<double>(points), 265031, "mesh input points");
  EXPECT_LT(surface->triangles.vertices.size(), points * 3 / 10)
      << "simplification removed too little";
  EXPECT_LE(static_cast<double>(triangles), 1.5 * 93991) << "published 93,991 triangles";
  EXPECT_TRUE(render::checkMesh(surface->mesh, "surface").empty());
  // The mesh's vertices are model points: in the world frame they lie inside the room.
  for (const auto& p : surface->mesh.positions)
    ASSERT_TRUE(p.x > -50 && p.x < 3100 && p.y > -50 && p.y < 3100 && p.z > -50 && p.z < 3100)
        << p.x << " " << p.y << " " << p.z;

  const auto dir = std::filesystem::temp_directory_path() / "procam_surface_model_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(model->writePly(dir / "surface.ply"));
  auto back = vision::readPly(dir / "surface.ply");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->cloud.size(), surface->triangles.vertices.size());
  EXPECT_EQ(back->faces.size(), surface->triangles.faces.size());

  std::vector<DepthErrorReport> reports;
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    reports.push_back(office.depth(*model, c));
    printReport(reports.back());
    expectStaticFigures(reports.back());
    const auto png = dir / ("depth_error_" + reports.back().camera + ".png");
    ASSERT_TRUE(writeDepthErrorPng(png, reports.back().error_mm, 10.0));
    EXPECT_GT(std::filesystem::file_size(png), 1000u);
  }
  std::printf("%s", depthErrorTable(reports).c_str());
}

// Pixels whose truth changed: depth (or whether a surface is seen), or what any projector lights
// there (a moved shadow changes the codes of a surface that itself stayed).
cv::Mat truthChanged(hw::sim::LightTransport& light, int camera,
                     const std::vector<cv::Mat>& before_projector, const cv::Mat& before_depth) {
  const cv::Mat depth = light.trueDepth(camera);
  cv::Mat changed(depth.size(), CV_8UC1, cv::Scalar(0));
  auto differs = [](float a, float b, float tol) {
    return std::isnan(a) != std::isnan(b) || (!std::isnan(a) && std::abs(a - b) > tol);
  };
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      if (differs(depth.at<float>(y, x), before_depth.at<float>(y, x), 1.0f))
        changed.at<std::uint8_t>(y, x) = 255;
  for (std::size_t p = 0; p < before_projector.size(); ++p) {
    const cv::Mat now = light.trueProjectorPixels(camera, static_cast<int>(p));
    for (int y = 0; y < now.rows; ++y)
      for (int x = 0; x < now.cols; ++x) {
        const cv::Vec2f a = now.at<cv::Vec2f>(y, x), b = before_projector[p].at<cv::Vec2f>(y, x);
        if (differs(a[0], b[0], 0.5f) || differs(a[1], b[1], 0.5f))
          changed.at<std::uint8_t>(y, x) = 255;
      }
  }
  return changed;
}

TEST_F(SurfaceModelOffice, BoardMovedAlongTheDeskIsUpdatedSparselyAndCorrectly) {
  Office& office = *office_;
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(base_));
  const int cameras = office.world->cameraCount();
  std::vector<cv::Mat> depth_before;
  std::vector<std::vector<cv::Mat>> proj_before(static_cast<std::size_t>(cameras));
  for (int c = 0; c < cameras; ++c) {
    depth_before.push_back(office.light->trueDepth(c));
    for (int p = 0; p < office.world->projectorCount(); ++p)
      proj_before[static_cast<std::size_t>(c)].push_back(office.light->trueProjectorPixels(c, p));
  }

  // 100 mm east along the desk, as it stands (the installation's placement of the board).
  const hw::sim::ObjectSpec* board = nullptr;
  for (const auto& o : office.world->installation().objects)
    if (o.name == "board") board = &o;
  ASSERT_NE(board, nullptr);
  const vision::Pose moved =
      hw::sim::poseFromPlacement(board->position_mm + cv::Vec3d(100, 0, 0), board->rotation_deg);
  const Restore restore{[&] {
    (void)office.world->moveObject(
        "board", hw::sim::poseFromPlacement(board->position_mm, board->rotation_deg));
  }};
  ASSERT_TRUE(office.world->moveObject("board", moved));
  const auto maps = office.scan({north_, desk_}, kBoardFrame);

  // The stale model against the new office: wrong where the board was and is.
  std::vector<double> stale_p99;
  for (int c = 0; c < cameras; ++c) stale_p99.push_back(office.depth(*model, c).all.p99_mm);

  const auto t0 = std::chrono::steady_clock::now();
  auto update = model->update(maps);
  ASSERT_TRUE(update) << update.error();
  std::printf("update: %.2f s, version %llu\n", secondsSince(t0),
              static_cast<unsigned long long>(update->version));
  EXPECT_EQ(update->version, 2u);
  EXPECT_TRUE(update->drifted_projectors.empty());
  EXPECT_TRUE(update->drifted_cameras.empty());
  int changed_pairs = 0;
  for (const auto& pc : update->pairs) {
    std::printf("  camera %d projector %d: %s, %zu px in %zu regions, %zu noisy\n", pc.camera,
                pc.projector, vision::changeKindName(pc.report.kind), pc.report.pixels.size(),
                pc.report.regions.size(), pc.report.noisy_pixels);
    EXPECT_NE(pc.report.kind, vision::ChangeKind::kDrift);
    EXPECT_NE(pc.report.kind, vision::ChangeKind::kDriftAndChange);
    changed_pairs += pc.report.kind == vision::ChangeKind::kSurfaceChanged;
  }
  EXPECT_GE(changed_pairs, 2);

  // Published per camera (cam_left, cam_right): true changes 2,913 / 3,100 and recomputed pixels
  // 2,879 / 3,064 (counts, within 1 %), none away from a true change (exact), the stale model's
  // p99 62.7 / 38.9 mm (what the move does: within 1.5x either way), after the update p99 7.1 /
  // 7.3 mm (at 1.5x).
  const double published_truth[2] = {2913, 3100}, published_updated[2] = {2879, 3064};
  const double published_stale_p99[2] = {62.7, 38.9}, published_after_p99[2] = {7.1, 7.3};
  ASSERT_EQ(cameras, 2);
  for (int c = 0; c < cameras; ++c) {
    const cv::Mat truth = truthChanged(*office.light, c, proj_before[static_cast<std::size_t>(c)],
                                       depth_before[static_cast<std::size_t>(c)]);
    // Which pixels the update recomputed: the model's fused map differs from before only there,
    // and update() reports their count; rebuild the set from the pair reports.
    cv::Mat updated(truth.size(), CV_8UC1, cv::Scalar(0));
    for (const auto& pc : update->pairs)
      if (pc.camera == c && pc.report.kind == vision::ChangeKind::kSurfaceChanged)
        for (std::int32_t i : pc.report.pixels) updated.ptr<std::uint8_t>(0)[i] = 255;
    const std::size_t n_updated = static_cast<std::size_t>(cv::countNonZero(updated));
    EXPECT_EQ(n_updated, update->updated_pixels[static_cast<std::size_t>(c)]);
    cv::Mat near_truth;
    cv::dilate(truth, near_truth, cv::Mat::ones(7, 7, CV_8UC1));
    cv::Mat outside;
    cv::bitwise_and(updated, ~near_truth, outside);
    cv::Mat found;
    cv::bitwise_and(truth, updated, found);
    const int n_truth = cv::countNonZero(truth);
    std::printf(
        "camera %d: truth changed %d px, updated %zu px (%.1f%% of the image), %d of "
        "them away from any true change, %d true changes found; box %dx%d at %d,%d\n",
        c, n_truth, n_updated, 100.0 * n_updated / truth.total(), cv::countNonZero(outside),
        cv::countNonZero(found), update->updated_box[static_cast<std::size_t>(c)].width,
        update->updated_box[static_cast<std::size_t>(c)].height,
        update->updated_box[static_cast<std::size_t>(c)].x,
        update->updated_box[static_cast<std::size_t>(c)].y);
    ASSERT_GT(n_truth, 500) << "the board's move should change what camera " << c << " sees";
    // Sparse: a small part of the image, and (almost) only where the truth changed.
    EXPECT_LT(n_updated, truth.total() / 10);
    EXPECT_GT(n_updated, static_cast<std::size_t>(n_truth) / 3);
    expectCount(n_truth, published_truth[c], "true changes, camera " + std::to_string(c));
    expectCount(static_cast<double>(n_updated), published_updated[c],
                "recomputed pixels, camera " + std::to_string(c));
    EXPECT_EQ(cv::countNonZero(outside), 0) << "recomputed away from a true change";

    const auto after = office.depth(*model, c);
    printReport(after);
    std::printf("camera %d: p99 stale %.1f mm, updated %.1f mm\n", c,
                stale_p99[static_cast<std::size_t>(c)], after.all.p99_mm);
    EXPECT_GT(stale_p99[static_cast<std::size_t>(c)], after.all.p99_mm);
    EXPECT_GT(stale_p99[static_cast<std::size_t>(c)], published_stale_p99[c] / 1.5);
    EXPECT_LT(stale_p99[static_cast<std::size_t>(c)], published_stale_p99[c] * 1.5);
    EXPECT_LE(after.all.p99_mm, 1.5 * published_after_p99[c]);
    expectStaticBounds(after, kTwoProjectorCoverage);
  }
}

// The world-to-device pose of a device turned by `deg` about its own vertical (y) axis, about
// its centre (how a mount creeps).
vision::Pose turned(const vision::Pose& pose, double deg) {
  const double a = deg * CV_PI / 180.0;
  const cv::Matx33d Ry(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  return {Ry * pose.R, Ry * pose.T};
}

TEST_F(SurfaceModelOffice, TurnedProjectorIsDetectedAsDriftAndRecoveredWithoutABoard) {
  Office& office = *office_;
  const int j = north_;
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(base_));

  const vision::Pose before = office.world->projector(j).world_to_device;
  const vision::Pose truth = turned(before, 1.0);
  const Restore restore{[&] { office.world->setProjectorPose(j, before); }};
  office.world->setProjectorPose(j, truth);
  const auto maps = office.scan({j}, kTurnedProjectorFrame);
  auto update = model->update(maps);
  ASSERT_TRUE(update) << update.error();
  for (const auto& pc : update->pairs) {
    std::printf("  camera %d projector %d: %s, %.2f px drift\n", pc.camera, pc.projector,
                vision::changeKindName(pc.report.kind), pc.report.drift_magnitude);
    EXPECT_EQ(pc.report.kind, vision::ChangeKind::kDrift);
    // Published 16.8-16.9 px: held to the print's resolution.
    EXPECT_GE(pc.report.drift_magnitude, 16.75);
    EXPECT_LE(pc.report.drift_magnitude, 16.95);
  }
  ASSERT_EQ(update->drifted_projectors, std::vector<int>{j});
  EXPECT_TRUE(update->drifted_cameras.empty());
  EXPECT_EQ(update->version, 1u) << "a drift must not be meshed as a changed office";

  // With the old pose the new codes triangulate wrong: the error this recovers from.
  const auto t0 = std::chrono::steady_clock::now();
  auto rec = recoverProjectorPose(*model, j, maps);
  ASSERT_TRUE(rec) << rec.error();
  const double rot_err = vision::rotationDifferenceDeg(rec->world_to_device.R, truth.R);
  const double pos_err = cv::norm(rec->world_to_device.centreOfTarget() - truth.centreOfTarget());
  std::printf(
      "projector %s: %zu pairs, %zu inliers, rms %.3f px, median %.3f px, moved %.3f deg "
      "%.2f mm; error %.4f deg %.2f mm (%.2f s)\n",
      office.world->projector(j).name.c_str(), rec->correspondences, rec->inliers, rec->rms_px,
      rec->median_px, rec->rotation_change_deg, rec->centre_change_mm, rot_err, pos_err,
      secondsSince(t0));
  EXPECT_NEAR(rec->rotation_change_deg, 1.0, 0.05);
  // Published: 50,131 correspondences, 49,805 inliers (within 1 %); error 0.0011 degrees and
  // 0.05 mm (at 1.5x); 0.41 px RMS, the codes' noise plus the model's depth error seen from the
  // projector (held at 0.6 px, tighter than 1.5x).
  expectCount(static_cast<double>(rec->correspondences), 50131, "correspondences");
  expectCount(static_cast<double>(rec->inliers), 49805, "inliers");
  EXPECT_LT(rot_err, 1.5 * 0.0011);
  EXPECT_LT(pos_err, 1.5 * 0.05);
  EXPECT_LT(rec->rms_px, 0.6);

  ASSERT_TRUE(model->setProjectorPose(j, rec->world_to_device, maps));
  EXPECT_EQ(model->surface()->version, 2u);
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    const auto r = office.depth(*model, c);
    printReport(r);
    expectStaticBounds(r, kTwoProjectorCoverage);
  }
}

// The code set a camera decodes when the projector turned while the set was shown: the planes
// of each axis down to `old_bits[axis]` (most significant first, the order the hidden plan
// shows them) lit by the old pose, the rest by the new one. Per pixel the Gray words of both
// decodes are mixed bit by bit and decoded again; a pixel valid in only one is invalid.
CodeMaps turnedDuringSet(const CodeMaps& before, const CodeMaps& after,
                         const vision::CodeSpec& spec, const int old_bits[2]) {
  CodeMaps out{before.camera, before.projector, cv::Mat(before.col.size(), CV_32F),
               cv::Mat(before.row.size(), CV_32F)};
  const cv::Mat* b[2] = {&before.col, &before.row};
  const cv::Mat* a[2] = {&after.col, &after.row};
  cv::Mat* o[2] = {&out.col, &out.row};
  for (int ax = 0; ax < 2; ++ax) {
    const vision::AxisCode& code = spec.axis(static_cast<vision::Axis>(ax));
    const std::uint32_t high =
        ((1u << code.bits) - 1u) & ~((1u << (code.bits - old_bits[ax])) - 1u);
    for (int i = 0; i < static_cast<int>(out.col.total()); ++i) {
      const float vb = b[ax]->ptr<float>(0)[i], va = a[ax]->ptr<float>(0)[i];
      float& v = o[ax]->ptr<float>(0)[i];
      v = std::nanf("");
      if (!std::isfinite(vb) || !std::isfinite(va)) continue;
      auto word = [&](float coord) {
        const auto c = static_cast<std::uint32_t>(std::max(0.0, std::round(code.codeOf(coord))));
        return c ^ (c >> 1);  // Gray
      };
      const std::uint32_t wb = word(vb), wa = word(va), w = (wb & high) | (wa & ~high);
      if (w == wa) {
        v = va;
      } else if (w == wb) {
        v = vb;
      } else {
        std::uint32_t c = w;
        for (std::uint32_t s = 1; s < 32; s <<= 1) c ^= c >> s;  // Gray to binary
        v = static_cast<float>(code.centreOf(c));
      }
    }
  }
  return out;
}

// Finite values and NaN in the same places, finite ones within tol.
double maxPointDifference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec3f p = a.at<cv::Vec3f>(y, x), q = b.at<cv::Vec3f>(y, x);
      if (std::isfinite(p[2]) != std::isfinite(q[2]))
        return std::numeric_limits<double>::infinity();
      if (std::isfinite(p[2])) worst = std::max(worst, cv::norm(cv::Vec3d(p - q)));
    }
  return worst;
}

// A projector turned while its set was being shown: the mixed codes must not enter the model
// (they are held); its next, clean set is a drift, autocalibrated; recalibrated with one
// camera's codes only, the other camera's pair is left out until its own set comes, and then
// the model equals one built afresh from the recovered pose and the new codes (its part redone,
// nothing left of the old codes), within the depth bounds against the simulation's truth.
TEST_F(SurfaceModelOffice, ProjectorTurnedDuringItsSetIsHeldThenItsPartRedone) {
  Office& office = *office_;
  const int j = north_;
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(base_));
  const vision::Pose before = office.world->projector(j).world_to_device;
  const vision::Pose truth = turned(before, 1.0);
  const Restore restore{[&] { office.world->setProjectorPose(j, before); }};
  office.world->setProjectorPose(j, truth);
  const auto after = office.scan({j}, kTurnedProjectorFrame);

  auto mix = [&](int old_column_planes) {
    const int old_bits[2] = {old_column_planes, 0};  // the rows come after the columns
    std::vector<CodeMaps> out;
    for (const auto& m : after)
      for (const auto& o : base_)
        if (o.camera == m.camera && o.projector == j)
          out.push_back(turnedDuringSet(o, m, office.code, old_bits));
    return out;
  };
  // Turned after the 8 coarsest of the 10 column planes: the codes fit a pose near the old one,
  // loosely (1.02 px RMS, 0.69 degree off the truth; EveryMixOfTwoPosesIsToldApart): refused.
  const auto late = mix(8);
  auto refused = recoverProjectorPose(*model, j, late);
  ASSERT_FALSE(refused) << "a pose from mixed codes was accepted";
  std::printf("  turned after 8 column planes: %s\n", refused.error().c_str());
  EXPECT_NE(refused.error().find("RMS"), std::string::npos) << refused.error();

  // Turned after the 5 coarsest column planes: no drift explains the codes, nearly every pixel
  // differs (97.4 / 99.2 %, EveryMixOfTwoPosesIsToldApart holds them): held.
  const auto mixed = mix(5);
  ASSERT_EQ(mixed.size(), after.size());
  std::vector<cv::Mat> points_before;
  for (int c = 0; c < office.world->cameraCount(); ++c)
    points_before.push_back(model->worldPoints(c).clone());
  auto held = model->update(mixed);
  ASSERT_TRUE(held) << held.error();
  for (const auto& pc : held->pairs)
    std::printf("  mixed set, camera %d: %s, %zu of %zu px changed\n", pc.camera,
                vision::changeKindName(pc.report.kind), pc.report.pixels.size(),
                pc.report.compared);
  EXPECT_EQ(held->held_projectors, std::vector<int>{j});
  EXPECT_TRUE(held->drifted_projectors.empty());
  EXPECT_EQ(held->version, 1u) << "held codes must not be meshed";
  for (int c = 0; c < office.world->cameraCount(); ++c)
    EXPECT_EQ(maxPointDifference(points_before[static_cast<std::size_t>(c)], model->worldPoints(c)),
              0.0)
        << "camera " << c << ": the mixed codes entered the model";

  auto drift = model->update(after);
  ASSERT_TRUE(drift) << drift.error();
  ASSERT_EQ(drift->drifted_projectors, std::vector<int>{j});
  auto rec = recoverProjectorPose(*model, j, after);
  ASSERT_TRUE(rec) << rec.error();
  // The same codes as TurnedProjectorIsDetectedAsDriftAndRecoveredWithoutABoard's (the same
  // frames): the same pose, held there.
  EXPECT_LT(vision::rotationDifferenceDeg(rec->world_to_device.R, truth.R), 1.5 * 0.0011);
  EXPECT_LT(cv::norm(rec->world_to_device.centreOfTarget() - truth.centreOfTarget()), 1.5 * 0.05);

  // Recalibrated from camera 0's codes alone: camera 1's pair holds the old pose's codes.
  std::vector<CodeMaps> first, second;
  for (const auto& m : after) (m.camera == 0 ? first : second).push_back(m);
  ASSERT_FALSE(second.empty());
  ASSERT_TRUE(model->setProjectorPose(j, rec->world_to_device, first));
  EXPECT_FALSE(model->awaitingCodes(0, j));
  EXPECT_TRUE(model->awaitingCodes(1, j));
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    const auto r = office.depth(*model, c);
    printReport(r);
    EXPECT_LT(r.all.rms_mm, kAllRmsMm) << r.camera << ": old codes with the new pose?";
    EXPECT_LT(r.all.p99_mm, kAllP99Mm) << r.camera << ": old codes with the new pose?";
  }
  auto renewed = model->update(second);
  ASSERT_TRUE(renewed) << renewed.error();
  ASSERT_EQ(renewed->pairs.size(), 1u);
  EXPECT_TRUE(renewed->pairs[0].renewed);
  EXPECT_TRUE(renewed->drifted_projectors.empty());
  EXPECT_FALSE(model->awaitingCodes(1, j));

  // The same model built afresh from the recovered pose and the new codes.
  UnitCalibration recalibrated = office.calibration;
  recalibrated.projectors[static_cast<std::size_t>(j)].world_to_device = rec->world_to_device;
  auto fresh = SurfaceModel::create(recalibrated);
  ASSERT_TRUE(fresh) << fresh.error();
  std::vector<CodeMaps> now = after;
  for (const auto& m : base_)
    if (m.projector != j) now.push_back(m);
  ASSERT_TRUE(fresh->build(now));
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    EXPECT_LT(maxPointDifference(fresh->worldPoints(c), model->worldPoints(c)), 1e-3)
        << "camera " << c << ": the projector's part was not redone";
    const auto r = office.depth(*model, c);
    printReport(r);
    expectStaticBounds(r, kTwoProjectorCoverage);
  }
}

// Turned after the 3 coarsest column planes: the drift still fits and the pose is good, but a
// part of the codes is wrong (old coarse planes, new fine ones). Those must be dropped, against
// the truth of the clean codes of the new pose, before the model takes the set.
TEST_F(SurfaceModelOffice, MixedCodesThatStillGiveAPoseAreDroppedBeforeTheModelTakesThem) {
  Office& office = *office_;
  const int j = north_;
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(base_));
  const vision::Pose before = office.world->projector(j).world_to_device;
  const vision::Pose truth = turned(before, 1.0);
  const Restore restore{[&] { office.world->setProjectorPose(j, before); }};
  office.world->setProjectorPose(j, truth);
  const auto after = office.scan({j}, kTurnedProjectorFrame);
  const int old_bits[2] = {3, 0};
  std::vector<CodeMaps> mixed;
  for (const auto& m : after)
    for (const auto& o : base_)
      if (o.camera == m.camera && o.projector == j)
        mixed.push_back(turnedDuringSet(o, m, office.code, old_bits));
  auto rec = recoverProjectorPose(*model, j, mixed);
  ASSERT_TRUE(rec) << rec.error();
  EXPECT_LT(vision::rotationDifferenceDeg(rec->world_to_device.R, truth.R), 1.5 * 0.0019);
  std::vector<std::size_t> dropped;
  // Published (cam_left, cam_right): 10,804 / 11,684 wrong codes (within 1 %), none kept (exact),
  // 0.4 % of the right ones dropped (at 1.5x); the depth after, 1.82 / 1.80 mm RMS, p99 6.51 /
  // 7.22 mm (at 1.5x); the set taken whole instead, 4.57 / 4.76 mm RMS (what the drop prevents:
  // within 1.5x either way).
  const double published_wrong[2] = {10804, 11684};
  const double published_rms[2] = {1.82, 1.80}, published_p99[2] = {6.51, 7.22};
  const double published_whole_rms[2] = {4.57, 4.76};
  auto kept = codesAgreeingWithPose(*model, j, mixed, rec->world_to_device,
                                    std::max(1.5, 3 * rec->rms_px), &dropped);
  ASSERT_TRUE(kept) << kept.error();
  ASSERT_EQ(kept->size(), mixed.size());
  for (std::size_t k = 0; k < mixed.size(); ++k) {
    // Truth: the clean codes of the new pose at the same camera pixels.
    const CodeMaps& clean = after[k];
    ASSERT_EQ(clean.camera, mixed[k].camera);
    const cv::Mat& world = model->worldPoints(clean.camera);
    std::size_t wrong = 0, wrong_kept = 0, right = 0, right_dropped = 0;
    for (int i = 0; i < static_cast<int>(world.total()); ++i) {
      const float mc = mixed[k].col.ptr<float>(0)[i], cc = clean.col.ptr<float>(0)[i];
      if (!std::isfinite(mc) || !std::isfinite(cc) || !std::isfinite(world.ptr<cv::Vec3f>(0)[i][2]))
        continue;
      const bool is_kept = std::isfinite((*kept)[k].col.ptr<float>(0)[i]);
      if (std::abs(mc - cc) > 4) {
        ++wrong;
        wrong_kept += is_kept;
      } else if (std::abs(mc - cc) < 0.5) {
        ++right;
        right_dropped += !is_kept;
      }
    }
    std::printf(
        "  camera %d: %zu dropped; %zu wrong codes (mixed), %zu of them kept; %zu right, %zu of "
        "them dropped\n",
        clean.camera, dropped[k], wrong, wrong_kept, right, right_dropped);
    EXPECT_GT(wrong, 1000u) << "the mixed set should have wrong codes";
    ASSERT_LT(clean.camera, 2);
    expectCount(static_cast<double>(wrong), published_wrong[clean.camera], "wrong codes");
    EXPECT_EQ(wrong_kept, 0u) << "mixed codes kept";
    EXPECT_LE(static_cast<double>(right_dropped), 1.5 * 0.004 * static_cast<double>(right))
        << "good codes dropped";
  }
  ASSERT_TRUE(model->setProjectorPose(j, rec->world_to_device, *kept));
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    const auto r = office.depth(*model, c);
    printReport(r);
    EXPECT_LT(r.all.rms_mm, kAllRmsMm) << r.camera;
    EXPECT_LT(r.all.p99_mm, kAllP99Mm) << r.camera;
    EXPECT_LE(r.all.rms_mm, 1.5 * published_rms[c]) << r.camera;
    EXPECT_LE(r.all.p99_mm, 1.5 * published_p99[c]) << r.camera;
  }
  // The same set taken whole: what the drop prevents.
  auto whole = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(whole) << whole.error();
  ASSERT_TRUE(whole->build(base_));
  ASSERT_TRUE(whole->setProjectorPose(j, rec->world_to_device, mixed));
  for (int c = 0; c < office.world->cameraCount(); ++c) {
    const auto r = office.depth(*whole, c);
    std::printf("taken whole, %s: all RMS %.2f p99 %.2f mm\n", r.camera.c_str(), r.all.rms_mm,
                r.all.p99_mm);
    EXPECT_GT(r.all.rms_mm, published_whole_rms[c] / 1.5) << r.camera;
    EXPECT_LT(r.all.rms_mm, published_whole_rms[c] * 1.5) << r.camera;
  }
}

// docs/surface_model_runtime.md's table of what a projector turned while its set is shown gives:
// the coarsest k of the 10 column planes from the old pose, the rest from the new, for every k,
// each against the model of the old pose. Per group of k the page gives ranges over k and the
// two cameras; the change kinds, holds and refusals are held exactly, the ranges to their print's
// resolution, the accepted poses' RMS and error at 1.5x the top.
struct MixFigures {
  int k_from, k_to;
  vision::ChangeKind kind;
  double drift_lo_px, drift_hi_px;        // drift magnitude (both pairs)
  double changed_lo_pct, changed_hi_pct;  // changed pixels of the compared
  bool held, accepted;
  double inliers_lo_pct, inliers_hi_pct;  // of the correspondences (the pose the codes give)
  double rms_lo_px, rms_hi_px, off_lo_deg, off_hi_deg;
};
constexpr MixFigures kMixFigures[] = {
    {1, 4, vision::ChangeKind::kDriftAndChange, 16.75, 16.95, 1.65, 24.55, false, true, 75.55,
     97.65, 0, 1.5 * 0.44, 0, 1.5 * 0.002},
    {5, 6, vision::ChangeKind::kSurfaceChanged, 0, 0, 92.85, 99.25, true, false, 32.85, 51.85, 0,
     1e9, 0, 1e9},
    {7, 8, vision::ChangeKind::kDriftAndChange, 0.65, 1.65, 2.35, 6.25, false, false, 98.55, 98.85,
     0.975, 1.025, 0.595, 0.695},
};

TEST_F(SurfaceModelOffice, EveryMixOfTwoPosesIsToldApart) {
  Office& office = *office_;
  const int j = north_;
  const vision::Pose before = office.world->projector(j).world_to_device;
  const vision::Pose truth = turned(before, 1.0);
  const Restore restore{[&] { office.world->setProjectorPose(j, before); }};
  office.world->setProjectorPose(j, truth);
  const auto after = office.scan({j}, kTurnedProjectorFrame);
  AutocalibrationOptions permissive;  // to measure the poses the defaults refuse
  permissive.min_inlier_fraction = 0;
  permissive.max_rms_px = 1e9;
  for (int k = 1; k <= 9; ++k) {
    const MixFigures* f = nullptr;
    for (const auto& g : kMixFigures)
      if (k >= g.k_from && k <= g.k_to) f = &g;
    const std::string at = "k " + std::to_string(k);
    const int old_bits[2] = {k, 0};
    std::vector<CodeMaps> mixed;
    for (const auto& m : after)
      for (const auto& o : base_)
        if (o.camera == m.camera && o.projector == j)
          mixed.push_back(turnedDuringSet(o, m, office.code, old_bits));
    // Each mix against the model of the old pose (a held projector's next set is taken).
    auto model = SurfaceModel::create(office.calibration);
    ASSERT_TRUE(model) << model.error();
    ASSERT_TRUE(model->build(base_));
    auto update = model->update(mixed);
    ASSERT_TRUE(update) << update.error();
    for (const auto& pc : update->pairs) {
      const double changed = 100.0 * static_cast<double>(pc.report.pixels.size()) /
                             static_cast<double>(pc.report.compared);
      std::printf("  k %d camera %d: %s, drift %.2f px, %zu of %zu px changed (%.1f %%)\n", k,
                  pc.camera, vision::changeKindName(pc.report.kind), pc.report.drift_magnitude,
                  pc.report.pixels.size(), pc.report.compared, changed);
      if (!f) continue;
      EXPECT_EQ(pc.report.kind, f->kind) << at;
      if (f->kind == vision::ChangeKind::kDriftAndChange) {
        EXPECT_GE(pc.report.drift_magnitude, f->drift_lo_px) << at;
        EXPECT_LE(pc.report.drift_magnitude, f->drift_hi_px) << at;
      }
      EXPECT_GE(changed, f->changed_lo_pct) << at;
      EXPECT_LE(changed, f->changed_hi_pct) << at;
    }
    std::printf("  k %d: drifted %zu, held %zu, version %llu\n", k,
                update->drifted_projectors.size(), update->held_projectors.size(),
                static_cast<unsigned long long>(update->version));
    auto rec = recoverProjectorPose(*model, j, mixed, permissive);
    ASSERT_TRUE(rec) << rec.error();
    auto accepted = recoverProjectorPose(*model, j, mixed);
    const double inliers =
        100.0 * static_cast<double>(rec->inliers) / static_cast<double>(rec->correspondences);
    const double off = vision::rotationDifferenceDeg(rec->world_to_device.R, truth.R);
    std::printf("  k %d: pose %zu of %zu inliers (%.1f %%), rms %.3f px, %.4f deg off; %s\n", k,
                rec->inliers, rec->correspondences, inliers, rec->rms_px, off,
                accepted ? "accepted" : accepted.error().c_str());
    if (!f) {
      // k = 9 (the finest plane alone from the new pose): refused as a pose, 0.95 px RMS, 0.86
      // degree off. Its change reports are not held: cam_right's pair reads "surface changed"
      // over 12 % without a drift, so the projector is neither drifted nor held and those mixed
      // codes enter the model (a finding, docs/figures.md "Found while mapping").
      EXPECT_FALSE(accepted) << at;
      EXPECT_NEAR(rec->rms_px, 0.95, 0.005) << at;
      EXPECT_NEAR(off, 0.86, 0.005) << at;
      continue;
    }
    EXPECT_EQ(update->version, 1u) << at << ": mixed codes were meshed";
    EXPECT_EQ(update->held_projectors, f->held ? std::vector<int>{j} : std::vector<int>{}) << at;
    EXPECT_EQ(update->drifted_projectors, f->held ? std::vector<int>{} : std::vector<int>{j}) << at;
    EXPECT_EQ(static_cast<bool>(accepted), f->accepted) << at;
    EXPECT_GE(inliers, f->inliers_lo_pct) << at;
    EXPECT_LE(inliers, f->inliers_hi_pct) << at;
    EXPECT_GE(rec->rms_px, f->rms_lo_px) << at;
    EXPECT_LE(rec->rms_px, f->rms_hi_px) << at;
    EXPECT_GE(off, f->off_lo_deg) << at;
    EXPECT_LE(off, f->off_hi_deg) << at;
  }
}

TEST_F(SurfaceModelOffice, TurnedCameraIsDetectedAsDriftAndRecoveredWithoutABoard) {
  Office& office = *office_;
  const int cam = office.world->cameraIndex("cam_right");
  auto model = SurfaceModel::create(office.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(base_));

  const vision::Pose before = office.world->camera(cam).world_to_device;
  const vision::Pose truth = turned(before, 1.0);
  const Restore restore{[&] { office.world->setCameraPose(cam, before); }};
  office.world->setCameraPose(cam, truth);
  const auto maps = office.scan({north_, desk_}, kTurnedCameraFrame);
  auto update = model->update(maps);
  ASSERT_TRUE(update) << update.error();
  for (const auto& pc : update->pairs)
    std::printf("  camera %d projector %d: %s, %.2f px drift, %zu of %zu px changed\n", pc.camera,
                pc.projector, vision::changeKindName(pc.report.kind), pc.report.drift_magnitude,
                pc.report.pixels.size(), pc.report.compared);
  // None of the moved camera's codes may be meshed as a changed office. The unmoved camera's
  // rescan of the still office may find a noise-level region (a few tens of pixels where codes
  // flip along a stripe edge, depending on the capture times' noise) and update it sparsely, as
  // it would any change.
  ASSERT_EQ(update->updated_pixels.size(), 2u);
  EXPECT_EQ(update->updated_pixels[static_cast<std::size_t>(cam)], 0u)
      << "a moved camera must not be meshed as a changed office";
  EXPECT_LT(update->updated_pixels[static_cast<std::size_t>(1 - cam)], 200u);
  ASSERT_EQ(update->drifted_cameras, std::vector<int>{cam});
  EXPECT_TRUE(update->drifted_projectors.empty());

  std::vector<CodeMaps> mine;
  for (const auto& m : maps)
    if (m.camera == cam) mine.push_back(m);
  auto rec = recoverCameraPose(*model, cam, mine);
  ASSERT_TRUE(rec) << rec.error();
  const double rot_err = vision::rotationDifferenceDeg(rec->world_to_device.R, truth.R);
  const double pos_err = cv::norm(rec->world_to_device.centreOfTarget() - truth.centreOfTarget());
  std::printf(
      "camera %s: %zu cells, %zu inliers, rms %.3f px, moved %.3f deg %.2f mm; error "
      "%.4f deg %.2f mm\n",
      office.world->camera(cam).name.c_str(), rec->correspondences, rec->inliers, rec->rms_px,
      rec->rotation_change_deg, rec->centre_change_mm, rot_err, pos_err);
  EXPECT_NEAR(rec->rotation_change_deg, 1.0, 0.05);
  // Published: 147,099 code cells (within 1 %), 0.52 px RMS, error 0.016 degrees and 1.01 mm
  // (at 1.5x).
  expectCount(static_cast<double>(rec->correspondences), 147099, "code cells");
  EXPECT_LT(rec->rms_px, 1.5 * 0.52);
  EXPECT_LT(rot_err, 1.5 * 0.016);
  EXPECT_LT(pos_err, 1.5 * 1.01);

  ASSERT_TRUE(model->setCameraPose(cam, rec->world_to_device, mine));
  // The model's pose now stands in for the truth of a moved camera: its depth is measured
  // against the simulation's new truth for the camera.
  const auto r = office.depth(*model, cam);
  printReport(r);
  expectStaticBounds(r, kTwoProjectorCoverage);
}

// docs/surface_model_runtime.md: the scan layouts give 42 planes (white, black, Gray columns and
// rows with their complements) and 22 (no complements) for the office's 800x600 projectors.
TEST(ScanLayouts, PlaneCountsForAn800x600Projector) {
  auto code = defaultScanCode({800, 600});
  ASSERT_TRUE(code) << code.error();
  auto full = vision::parseLayout(kDefaultScanLayout, *code);
  ASSERT_TRUE(full) << full.error();
  EXPECT_EQ(full->size(), 42u);
  auto fast = vision::parseLayout(kFastScanLayout, *code);
  ASSERT_TRUE(fast) << fast.error();
  EXPECT_EQ(fast->size(), 22u);
}

TEST(SurfaceModelErrors, BadInputIsNamed) {
  UnitCalibration empty;
  auto none = SurfaceModel::create(empty);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().find("expected at least one"), std::string::npos) << none.error();

  UnitCalibration cal;
  vision::CameraModel cm;
  cm.K = cv::Matx33d(500, 0, 32, 0, 500, 24, 0, 0, 1);
  cm.size = {64, 48};
  vision::CameraModel pm = cm;
  pm.size = {80, 60};
  cal.cameras.push_back({"cam", cm, {}, 0.1, true});
  vision::Pose proj_pose;
  proj_pose.T = {-300, 0, 0};
  cal.projectors.push_back({"proj", pm, proj_pose, 0.1, true});
  auto model = SurfaceModel::create(cal);
  ASSERT_TRUE(model) << model.error();
  const std::vector<CodeMaps> wrong{{0, 0, cv::Mat(10, 10, CV_32F), cv::Mat()}};
  auto b = model->build(wrong);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().find("col map is 10x10"), std::string::npos) << b.error();
  EXPECT_NE(b.error().find("expected 64x48"), std::string::npos) << b.error();
  const std::vector<CodeMaps> unknown{{0, 3, cv::Mat(48, 64, CV_32F), cv::Mat()}};
  auto u = model->update(unknown);
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().find("projector 0..0"), std::string::npos) << u.error();
  EXPECT_FALSE(model->writePly(std::filesystem::temp_directory_path() / "never.ply"));
  EXPECT_FALSE(writeDepthErrorPng("x.png", cv::Mat(4, 4, CV_32F, cv::Scalar(1)), 0.0));
}

}  // namespace
}  // namespace procam::unit
