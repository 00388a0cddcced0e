// The surface model's run-time costs that docs/surface_model_runtime.md publishes, on the shipped
// office through the light transport (tests/firmware_host/office_scan.hpp): one projector's
// 22-plane scan with both cameras, the five-projector model's build (ten tables, fusion, two
// simplifications), and the sparse update after the board moved 100 mm along the desk (change
// detection of 4 pairs, re-triangulation, re-fusion, re-mesh), each against the full build it
// spares as the peer. Wall time: the model builds on every core.
#include <benchmark/benchmark.h>

#include "hw/sim/scene.hpp"
#include "tests/firmware_host/office_scan.hpp"

namespace procam::unit {
namespace {

using test::Office;

struct Scans {
  Office office = Office::make();
  int north = office.world->projectorIndex("wall_north");
  int desk = office.world->projectorIndex("desk");
  std::vector<CodeMaps> base = office.scan({north, desk}, 1);
  std::vector<CodeMaps> all = office.scan(office.allProjectors(), 1001);
  std::vector<CodeMaps> moved = scanMoved();

  // The board 100 mm east along the desk (as surface_model_test's board case), then back.
  std::vector<CodeMaps> scanMoved() {
    const hw::sim::ObjectSpec* board = nullptr;
    for (const auto& o : office.world->installation().objects)
      if (o.name == "board") board = &o;
    if (board == nullptr) throw std::runtime_error("the office has no board");
    const auto at = [&](cv::Vec3d shift) {
      return hw::sim::poseFromPlacement(board->position_mm + shift, board->rotation_deg);
    };
    if (!office.world->moveObject("board", at({100, 0, 0})))
      throw std::runtime_error("cannot move the board");
    auto maps = office.scan({north, desk}, 2001);
    (void)office.world->moveObject("board", at({0, 0, 0}));
    return maps;
  }
};

Scans& scans() {
  static Scans s;
  return s;
}

SurfaceModel built(const std::vector<CodeMaps>& maps) {
  auto model = SurfaceModel::create(scans().office.calibration);
  if (!model) throw std::runtime_error(model.error());
  if (auto r = model->build(maps); !r) throw std::runtime_error(r.error());
  return std::move(*model);
}

void BM_ScanOneProjector(benchmark::State& state) {
  Scans& s = scans();
  std::int64_t frame = 3001;
  for (auto _ : state) {
    auto maps = s.office.scan({s.north}, frame);
    frame += 100;
    benchmark::DoNotOptimize(maps);
  }
}
BENCHMARK(BM_ScanOneProjector)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

void BM_BuildFiveProjectorModel(benchmark::State& state) {
  Scans& s = scans();
  for (auto _ : state) benchmark::DoNotOptimize(built(s.all));
}
BENCHMARK(BM_BuildFiveProjectorModel)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

// The peer: what the update spares, building the two-projector model again from scratch.
void BM_BuildTwoProjectorModel(benchmark::State& state) {
  Scans& s = scans();
  for (auto _ : state) benchmark::DoNotOptimize(built(s.moved));
}
BENCHMARK(BM_BuildTwoProjectorModel)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

void BM_UpdateAfterTheBoardMoved(benchmark::State& state) {
  Scans& s = scans();
  for (auto _ : state) {
    state.PauseTiming();
    SurfaceModel model = built(s.base);
    state.ResumeTiming();
    auto update = model.update(s.moved);
    if (!update) state.SkipWithError(update.error().c_str());
    benchmark::DoNotOptimize(update);
  }
}
BENCHMARK(BM_UpdateAfterTheBoardMoved)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

}  // namespace
}  // namespace procam::unit
