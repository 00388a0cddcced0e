// Every projector of the shipped office, wall_south included, scanned the way procamd's scan
// stage scans (through the executive, simulated GPIO and V4L2; 22 planes; stripe-centre codes),
// with the true devices as the calibration, and judged against the simulation's truth: per pair
// and surface the decoded codes and the pair's own depth, then the fused model per surface.
//
// Why these bounds (docs/surface_model_runtime.md publishes the figures; docs/figures.md maps
// them to the assertions at issue 21's rule). Stripe-centre codes are quantised to the projector
// pixel: 1/sqrt(12) px an axis, sqrt(2/12) = 0.41 px for the two together, which is what every
// pair measures; anything that decodes wrong codes (light of another projector, low contrast, a
// person moving through the sequence) shows as codes more than 2 px off or as codes where the
// truth says the projector lights nothing. Fused depth: 0.4-2.75 mm RMS, p99 under 6 mm on every
// surface, each held at 1.5x its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>

#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/ground_truth/surface_model_pair_truth.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "hw/sim/installation.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::unit {
namespace {

// Per pair (the page's "every pair, person still" row). Code RMS: sqrt(2/12) on every pair, held
// within 0.01 px. Wrong codes (> 2 px off): 0-9 a pair (the poster's), held at 1.5x the top.
constexpr double kCodeRmsPx = 0.408, kCodeRmsTolerancePx = 0.01;
constexpr double kMaxWrong = 1.5 * 9;
// Codes where the truth says the projector lights nothing: up to 0.55 % of a pair's pixels, along
// its beam's and shadows' edges (the lens spreads light about a pixel past them), nearly all
// within millimetres of the truth; up to 0.065 % (wall_north's) more than 25 mm off. Held at 1.5x
// the top. A person walking through wall_south's sequence made 87 % of that pair's codes such
// codes.
constexpr double kUnlitFraction = 1.5 * 0.0055, kUnlitFarFraction = 1.5 * 0.00065;
// The pair's own depth: 0.55-2.80 mm RMS; held at 4 mm (tighter than 1.5x the top, 4.2 mm).
constexpr double kPairDepthRmsMm = 4.0;
// Decoded pixels a pair: 3,802-108,718 (cam_left / wall_south to cam_right / desk), the ends held
// within 1 %.
constexpr double kFewestDecoded = 3802, kMostDecoded = 108718;
// wall_south's pairs on the person: cam_left's head and cam_right's torso, decoded pixels (within
// 1 %) and the pair's depth RMS (at 1.5x).
struct PairFigure {
  const char *camera, *surface;
  double decoded, depth_rms_mm;
};
constexpr PairFigure kWallSouthFigures[] = {{"cam_left", "person.head", 3024, 0.54},
                                            {"cam_right", "person.torso", 5113, 0.60}};

// The fused model, the page's "after" table: each surface at 1.5x its own RMS and p99, its pixels
// within 1 %; |mean| over 5000 pixels at 1.5x the largest (0.06 mm, cam_right's west wall); the
// whole view at 2.9 / 7 mm (tighter than 1.5x its 2.10 mm / 5.13 mm) and coverage within 0.01 of
// 0.738-0.739.
struct SurfaceFigure {
  const char *camera, *surface;
  double pixels, rms_mm, p99_mm;
};
constexpr SurfaceFigure kFusedFigures[] = {
    {"cam_left", "board.face", 10173, 1.42, 3.34},
    {"cam_left", "desk.top", 15391, 1.43, 3.46},
    {"cam_left", "person.head", 3346, 0.43, 1.01},
    {"cam_left", "person.torso", 778, 0.40, 0.91},
    {"cam_left", "poster.print", 7722, 0.99, 2.05},
    {"cam_left", "room.floor", 43936, 2.06, 4.81},
    {"cam_left", "room.wall_east", 46659, 2.71, 5.84},
    {"cam_left", "room.wall_north", 76035, 2.18, 4.79},
    {"cam_left", "room.wall_west", 17588, 1.29, 2.66},
    {"cam_right", "board.face", 10378, 1.42, 3.45},
    {"cam_right", "desk.top", 15680, 1.44, 3.46},
    {"cam_right", "person.torso", 5114, 0.56, 1.34},
    {"cam_right", "poster.print", 935, 2.27, 4.20},
    {"cam_right", "room.floor", 45040, 2.03, 4.78},
    {"cam_right", "room.wall_east", 25334, 1.14, 2.55},
    {"cam_right", "room.wall_north", 77785, 2.20, 4.79},
    {"cam_right", "room.wall_west", 41696, 2.75, 5.91},
};
constexpr double kBiasMm = 1.5 * 0.06;
constexpr double kAllRmsMm = 2.9, kAllP99Mm = 7.0, kCoverage = 0.738 - 0.01;

struct Scanned {
  std::unique_ptr<SimUnit> unit;
  UnitCalibration calibration;
  std::vector<CodeMaps> maps;
};

// The office as procamd's job has it: the person stands still at the start of their path while
// the unit measures (a walking person smears a code set and is gone from where it was measured).
Scanned scanEveryProjector() {
  const auto root = test::sourceDir();
  auto inst = hw::sim::loadInstallationFile((root / "hw/installations/office1998.yaml").string());
  if (!inst) throw std::runtime_error(inst.error());
  for (auto& o : inst->objects)
    if (!o.path.waypoints.empty()) {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  auto unit_desc = hw::loadUnitFile((root / "hw/units/default.yaml").string());
  if (!unit_desc) throw std::runtime_error(unit_desc.error());
  auto sim = SimUnit::create(*unit_desc, *inst, {});
  if (!sim) throw std::runtime_error(sim.error());
  Scanned s{std::move(*sim), {}, {}};
  auto& world = s.unit->world();
  for (int c = 0; c < world.cameraCount(); ++c)
    s.calibration.cameras.push_back(
        {world.camera(c).name, world.camera(c).model, world.camera(c).world_to_device, 0.0, true});
  for (int p = 0; p < world.projectorCount(); ++p)
    s.calibration.projectors.push_back({world.projector(p).name, world.projector(p).model,
                                        world.projector(p).world_to_device, 0.0, true});
  RigPlaneCapture capture(*s.unit);
  for (int p = 0; p < world.projectorCount(); ++p) {
    auto spec = defaultScanCode(world.projector(p).model.size);
    if (!spec) throw std::runtime_error(spec.error());
    auto frames = vision::parseLayout(kFastScanLayout, *spec);
    if (!frames) throw std::runtime_error(frames.error());
    auto scan = scanProjector(capture, p, *spec, *frames, host::scanOptions());
    if (!scan) throw std::runtime_error(scan.error());
    for (int c = 0; c < world.cameraCount(); ++c)
      s.maps.push_back({c, p, scan->cameras[static_cast<std::size_t>(c)].col,
                        scan->cameras[static_cast<std::size_t>(c)].row});
  }
  return s;
}

class EveryProjector : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scanned_ = std::make_unique<Scanned>(scanEveryProjector()); }
  static void TearDownTestSuite() { scanned_.reset(); }
  static std::unique_ptr<Scanned> scanned_;
};
std::unique_ptr<Scanned> EveryProjector::scanned_;

TEST_F(EveryProjector, EveryPairDecodesTheTrueProjectorPixels) {
  Scanned& s = *scanned_;
  const SurfaceModelOptions defaults;
  std::vector<PairTruthReport> reports;
  for (const CodeMaps& m : s.maps) {
    auto r = pairTruthInSimulation(s.unit->light(), s.calibration, m, defaults.max_ray_gap_mm);
    ASSERT_TRUE(r) << r.error();
    reports.push_back(std::move(*r));
  }
  std::printf("%s", pairTruthTable(reports).c_str());
  int wall_south_lit = 0;
  double fewest = 1e300, most = 0;
  std::size_t wall_south_figures = 0;
  for (const auto& r : reports) {
    const auto& a = r.all;
    const std::string what = r.camera + " / " + r.projector;
    if (r.projector == "wall_south") {
      wall_south_lit += static_cast<int>(a.lit);
      for (const auto& f : kWallSouthFigures)
        for (const auto& su : r.surfaces)
          if (r.camera == f.camera && su.surface == f.surface) {
            ++wall_south_figures;
            EXPECT_NEAR(static_cast<double>(su.decoded), f.decoded, 0.01 * f.decoded)
                << what << " " << su.surface;
            EXPECT_LE(su.depth_rms_mm, 1.5 * f.depth_rms_mm) << what << " " << su.surface;
          }
    }
    if (a.lit < 500) continue;  // a projector this camera barely sees: nothing to judge
    fewest = std::min(fewest, static_cast<double>(a.decoded));
    most = std::max(most, static_cast<double>(a.decoded));
    EXPECT_NEAR(a.code_rms_px, kCodeRmsPx, kCodeRmsTolerancePx) << what;
    EXPECT_LE(static_cast<double>(a.wrong), kMaxWrong) << what;
    EXPECT_LE(static_cast<double>(a.unlit), kUnlitFraction * static_cast<double>(a.decoded))
        << what << ": codes where the projector lights nothing";
    EXPECT_LE(static_cast<double>(a.unlit_far), kUnlitFarFraction * static_cast<double>(a.decoded))
        << what << ": codes where the projector lights nothing, far from the true depth";
    // The pair's own points, before fusion: one projector's depth noise, no outliers.
    EXPECT_LT(a.depth_rms_mm, kPairDepthRmsMm) << what;
  }
  EXPECT_EQ(wall_south_figures, std::size(kWallSouthFigures));
  EXPECT_NEAR(fewest, kFewestDecoded, 0.01 * kFewestDecoded);
  EXPECT_NEAR(most, kMostDecoded, 0.01 * kMostDecoded);
  // wall_south lights the person's back and head for both cameras.
  EXPECT_GT(wall_south_lit, 2000);
}

TEST_F(EveryProjector, FusedModelMeetsTheBoundsOnEverySurface) {
  Scanned& s = *scanned_;
  auto model = SurfaceModel::create(s.calibration);
  ASSERT_TRUE(model) << model.error();
  ASSERT_TRUE(model->build(s.maps));
  std::vector<DepthErrorReport> reports;
  for (int c = 0; c < static_cast<int>(s.calibration.cameras.size()); ++c) {
    auto r = depthErrorInSimulation(s.unit->light(), c, model->worldPoints(c));
    ASSERT_TRUE(r) << r.error();
    reports.push_back(std::move(*r));
  }
  std::printf("%s", depthErrorTable(reports).c_str());
  bool floor = false, person = false;
  for (const auto& r : reports) {
    std::printf("%s: coverage %.3f\n", r.camera.c_str(), r.coverage());
    EXPECT_GE(r.coverage(), kCoverage) << r.camera;
    std::size_t published = 0;
    for (const auto& f : kFusedFigures) published += r.camera == f.camera;
    EXPECT_EQ(r.surfaces.size(), published) << r.camera << ": surfaces not as published";
    EXPECT_LT(r.all.rms_mm, kAllRmsMm) << r.camera;
    EXPECT_LT(r.all.p99_mm, kAllP99Mm) << r.camera;
    for (const auto& su : r.surfaces) {
      const std::string what = r.camera + " " + su.surface;
      floor |= su.surface == "room.floor";
      person |= su.surface.rfind("person.", 0) == 0;
      const SurfaceFigure* f = nullptr;
      for (const auto& g : kFusedFigures)
        if (r.camera == g.camera && su.surface == g.surface) f = &g;
      if (!f) {
        ADD_FAILURE() << what << ": not in docs/surface_model_runtime.md's table";
        continue;
      }
      EXPECT_NEAR(static_cast<double>(su.pixels), f->pixels, 0.01 * f->pixels) << what;
      EXPECT_LE(su.rms_mm, 1.5 * f->rms_mm) << what << ": published " << f->rms_mm;
      EXPECT_LE(su.p99_mm, 1.5 * f->p99_mm) << what << ": published " << f->p99_mm;
      // A fusion that prefers one side (the nearer of two projectors, say) shows as a bias of a
      // few tenths of a millimetre on the surfaces two projectors share.
      if (su.pixels > 5000) {
        EXPECT_LT(std::abs(su.mean_mm), kBiasMm) << what << ": biased";
      }
    }
  }
  EXPECT_TRUE(floor && person) << "expected the floor and the person among the surfaces judged";
}

}  // namespace
}  // namespace procam::unit
