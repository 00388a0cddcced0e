// Every projector of the shipped office, wall_south included, scanned the way procamd's scan
// stage scans (through the executive, simulated GPIO and V4L2; 22 planes; stripe-centre codes),
// with the true devices as the calibration, and judged against the simulation's truth: per pair
// and surface the decoded codes and the pair's own depth, then the fused model per surface.
//
// Why these bounds (docs/surface_model_runtime.md has the figures). Stripe-centre codes are
// quantised to the projector pixel: 1/sqrt(12) px an axis, sqrt(2/12) = 0.41 px for the two
// together, which is what every pair measures; anything that decodes wrong codes (light of
// another projector, low contrast, a person moving through the sequence) shows as codes more
// than 2 px off or as codes where the truth says the projector lights nothing. Fused depth:
// 1.2-2.8 mm RMS and p99 under 6 mm on every surface; bounds ~1.35x above the worst.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

constexpr double kCodeRmsPx = 0.5;       // measured 0.41 on every pair
constexpr double kWrongFraction = 0.02;  // of lit pixels; measured at most 1.4% (the poster)
// Codes where the truth says the projector lights nothing: up to 0.55% of a pair's pixels, along
// its beam's and shadows' edges (the lens spreads light about a pixel past them), nearly all
// within millimetres of the truth; 0.07% (wall_north's) more than 25 mm off. A person walking
// through wall_south's sequence made 87% of that pair's codes such codes.
constexpr double kUnlitFraction = 0.01, kUnlitFarFraction = 0.0015;
constexpr double kSurfaceRmsMm = 3.7, kSurfaceP99Mm = 8.0, kBiasMm = 0.15;
constexpr double kAllRmsMm = 2.9, kAllP99Mm = 7.0, kCoverage = 0.72;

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
  for (const auto& r : reports) {
    const auto& a = r.all;
    const std::string what = r.camera + " / " + r.projector;
    if (r.projector == "wall_south") wall_south_lit += static_cast<int>(a.lit);
    if (a.lit < 500) continue;  // a projector this camera barely sees: nothing to judge
    EXPECT_LT(a.code_rms_px, kCodeRmsPx) << what;
    EXPECT_LT(static_cast<double>(a.wrong), kWrongFraction * static_cast<double>(a.lit)) << what;
    EXPECT_LT(static_cast<double>(a.unlit), kUnlitFraction * static_cast<double>(a.decoded))
        << what << ": codes where the projector lights nothing";
    EXPECT_LT(static_cast<double>(a.unlit_far), kUnlitFarFraction * static_cast<double>(a.decoded))
        << what << ": codes where the projector lights nothing, far from the true depth";
    // The pair's own points, before fusion: one projector's depth noise, no outliers.
    EXPECT_LT(a.depth_rms_mm, 4.0) << what;
  }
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
    EXPECT_GT(r.coverage(), kCoverage) << r.camera;
    EXPECT_LT(r.all.rms_mm, kAllRmsMm) << r.camera;
    EXPECT_LT(r.all.p99_mm, kAllP99Mm) << r.camera;
    for (const auto& su : r.surfaces) {
      const std::string what = r.camera + " " + su.surface;
      floor |= su.surface == "room.floor";
      person |= su.surface.rfind("person.", 0) == 0;
      EXPECT_LT(su.rms_mm, kSurfaceRmsMm) << what;
      EXPECT_LT(su.p99_mm, kSurfaceP99Mm) << what;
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
