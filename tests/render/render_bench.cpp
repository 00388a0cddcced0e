// The renderer at the seed's scale (issue 7): five 800x600 projectors (four on the walls of a
// 10 ft office, one looking down on the desk), a 1024x768 desired view, a 20k-triangle display
// surface (the office's walls and floor) and a 100k-triangle textured scene, on whatever GLES
// driver EGL finds (Mesa's llvmpipe on the CI machine). Compared in the same run:
//  - TwoPass: one frame as procam renders it (pass 1 once, pass 2 + composite per projector,
//    packing into the atlas);
//  - JobDrawing: the drawing procamd's job makes (both passes, the drive images read back; the
//    job packs every frame on the CPU from the last drawing);
//  - SceneAgainPerProjector: the conventional way the seed compares with, the scene rendered
//    again for every projector (pass 1 five times, each followed by that projector's pass 2);
//  - SceneFromEachProjector: for scale, the scene alone drawn once from each projector's view
//    (a single pass per projector, which is not even correct for a tracked viewer).
// Frames per second = items_per_second (real time; llvmpipe renders on its own threads, so the
// main thread's CPU time would not count the work). glFinish ends every frame.
#include <benchmark/benchmark.h>

#include <GLES3/gl3.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "sched/plan_builder.hpp"
#include "tests/render/render_test_support.hpp"

namespace procam::render::test {
namespace {

constexpr double kRoom = 3048;  // 10 ft in mm; world y up, floor y = 0, walls at 0 and kRoom

// A UV sphere of 2 * rings * segments triangles (about), textured with a smooth picture.
Mesh sphere(const glm::dvec3& centre, double radius, int rings, int segments) {
  Mesh m;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * s / segments;
      const glm::dvec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      m.positions.emplace_back(centre + radius * n);
      m.normals.emplace_back(n);
      m.uvs.emplace_back(static_cast<float>(double(s) / segments),
                         static_cast<float>(double(r) / rings));
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const auto a = static_cast<std::uint32_t>(r * (segments + 1) + s);
      const auto b = a + 1, c = a + static_cast<std::uint32_t>(segments + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  m.texture = smoothPicture({512, 256}, 2);
  return m;
}

// A projector on the ceiling looking straight down (image "down" along world +z).
ProjectorSetup lookingDown(const glm::dvec3& position, cv::Size size) {
  const PinholeView v = lookAtView(position, position - glm::dvec3(0, 1, 0), {0, 0, 1}, size, 70);
  ProjectorSetup s;
  s.model.K = cv::Matx33d(v.fx, 0, v.cx, 0, v.fy, v.cy, 0, 0, 1);
  s.model.size = size;
  s.world_to_projector = poseOf(v);
  return s;
}

struct Setup {
  std::unique_ptr<Renderer> renderer;
  std::vector<PinholeView> projector_views;
  std::vector<RenderTarget> projector_targets;
  ScenePass scene_pass;
  std::optional<GpuMesh> scene_gpu;
  PinholeView eye;
  sched::SlotPlan plan;
  std::size_t surface_triangles = 0, scene_triangles = 0;
};

Setup* setup() {
  static std::unique_ptr<Setup> s = []() -> std::unique_ptr<Setup> {
    std::string why;
    EglContext* ctx = sharedContext(&why);
    if (ctx == nullptr) {
      std::fprintf(stderr, "render_bench: no EGL: %s\n", why.c_str());
      return nullptr;
    }
    auto out = std::make_unique<Setup>();
    // Walls and floor, 45 x 45 quads each: 5 * 2 * 2025 = 20,250 triangles.
    const int n = 45;
    Mesh surface = quad({0, 0, 0}, {kRoom, 0, 0}, {0, 0, kRoom}, n);            // floor
    appendMesh(surface, quad({0, 0, 0}, {kRoom, 0, 0}, {0, kRoom, 0}, n));      // wall z = 0
    appendMesh(surface, quad({0, 0, kRoom}, {kRoom, 0, 0}, {0, kRoom, 0}, n));  // wall z = room
    appendMesh(surface, quad({0, 0, 0}, {0, 0, kRoom}, {0, kRoom, 0}, n));      // wall x = 0
    appendMesh(surface, quad({kRoom, 0, 0}, {0, 0, kRoom}, {0, kRoom, 0}, n));  // wall x = room
    out->surface_triangles = surface.triangleCount();
    // A 100k-triangle scene in the middle of the room (224 rings x 224 segments).
    const Mesh scene = sphere({kRoom / 2, 1100, kRoom / 2}, 500, 224, 224);
    out->scene_triangles = scene.triangleCount();

    const cv::Size proj(800, 600);
    const double c = kRoom / 2, top = kRoom - 150;
    std::vector<ProjectorSetup> setups = {
        projectorAt({c, top, kRoom - 150}, {c, 1000, 0}, proj, 60),  // onto wall z = 0
        projectorAt({c, top, 150}, {c, 1000, kRoom}, proj, 60),      // onto wall z = room
        projectorAt({kRoom - 150, top, c}, {0, 1000, c}, proj, 60),  // onto wall x = 0
        projectorAt({150, top, c}, {kRoom, 1000, c}, proj, 60),      // onto wall x = room
        lookingDown({c, top, c}, proj)};                             // onto the floor/desk
    RendererOptions opt;
    opt.eye_size = {1024, 768};
    auto r = Renderer::create(*ctx, setups, opt);
    if (!r) {
      std::fprintf(stderr, "render_bench: %s\n", r.error().c_str());
      return nullptr;
    }
    out->renderer = std::move(*r);
    if (auto ok = out->renderer->setSurface(surface); !ok) {
      std::fprintf(stderr, "render_bench: %s\n", ok.error().c_str());
      return nullptr;
    }
    if (auto ok = out->renderer->setScene(scene); !ok) {
      std::fprintf(stderr, "render_bench: %s\n", ok.error().c_str());
      return nullptr;
    }
    out->eye = eyeAt({c + 300, 1650, kRoom - 700}, {c, 1100, c}, opt.eye_size, 90);
    sched::UnitTiming unit;
    unit.projectors.resize(setups.size());
    sched::PlanRequest req;
    req.display_leds = "rgb";
    auto plan = sched::buildPlan(req, unit);
    if (!plan) {
      std::fprintf(stderr, "render_bench: %s\n", plan.error().c_str());
      return nullptr;
    }
    out->plan = std::move(*plan);
    auto sp = ScenePass::create();
    auto g = GpuMesh::upload(scene);
    if (!sp || !g) return nullptr;
    out->scene_pass = std::move(*sp);
    out->scene_gpu = std::move(*g);
    for (int i = 0; i < out->renderer->projectorCount(); ++i) {
      PinholeView v = out->renderer->idealView(i);
      fitDepthRange(v, {out->scene_gpu->bounds().begin(), out->scene_gpu->bounds().end()});
      out->projector_views.push_back(v);
      auto t = makeRenderTarget(v.size(), GL_SRGB8_ALPHA8, true);
      if (!t) return nullptr;
      out->projector_targets.push_back(std::move(*t));
    }
    return out;
  }();
  return s.get();
}

void report(benchmark::State& state, const Setup& s) {
  state.SetItemsProcessed(state.iterations());  // frames
  state.counters["projectors"] = s.renderer->projectorCount();
  state.counters["surface_tris"] = static_cast<double>(s.surface_triangles);
  state.counters["scene_tris"] = static_cast<double>(s.scene_triangles);
}

void BM_TwoPass(benchmark::State& state) {
  Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("no renderer (see stderr)");
    return;
  }
  std::int64_t f = 0;
  for (auto _ : state) {
    auto ok = s->renderer->renderFrame(s->eye, s->plan.frame(f), f);
    glFinish();
    if (!ok) state.SkipWithError(ok.error().c_str());
    ++f;
  }
  report(state, *s);
}

// The drawing procamd's job makes (DisplayPipeline::renderDrives on its drawing lane): both
// passes, then each projector's drive image read back for the CPU packer, which packs every
// frame from the last drawing (display_pack_bench times that part).
void BM_JobDrawing(benchmark::State& state) {
  Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("no renderer (see stderr)");
    return;
  }
  for (auto _ : state) {
    auto ok = s->renderer->renderDesired(s->eye);
    if (ok) ok = s->renderer->renderProjectors();
    if (!ok) state.SkipWithError(ok.error().c_str());
    for (int j = 0; j < s->renderer->projectorCount(); ++j)
      benchmark::DoNotOptimize(s->renderer->driveImage(j).data);
  }
  report(state, *s);
}

void BM_SceneAgainPerProjector(benchmark::State& state) {
  Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("no renderer (see stderr)");
    return;
  }
  std::int64_t f = 0;
  for (auto _ : state) {
    // Pass 1 for every projector (the last one's result feeds all pass 2s: the same work as one
    // pass 1 + pass 2 per projector, with the public API). glFinish after each: a conventional
    // renderer consumes each projector's image before drawing the next, and without it llvmpipe
    // drops the queued draws of a target that is cleared again before they ran.
    for (int i = 0; i < s->renderer->projectorCount(); ++i) {
      auto ok = s->renderer->renderDesired(s->eye);
      glFinish();
      if (!ok) state.SkipWithError(ok.error().c_str());
    }
    auto ok = s->renderer->renderProjectors();
    if (ok) ok = s->renderer->pack(s->plan.frame(f), f);
    glFinish();
    if (!ok) state.SkipWithError(ok.error().c_str());
    ++f;
  }
  report(state, *s);
}

void BM_SceneFromEachProjector(benchmark::State& state) {
  Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("no renderer (see stderr)");
    return;
  }
  for (auto _ : state) {
    for (std::size_t i = 0; i < s->projector_views.size(); ++i)
      s->scene_pass.drawScene(*s->scene_gpu, s->projector_views[i], SceneShading{},
                              s->projector_targets[i],
                              cv::Rect({0, 0}, s->projector_views[i].size()));
    glFinish();
  }
  report(state, *s);
}

// The two-pass frame by stage (after one whole frame, so every stage has its inputs).
enum class Stage { kPass1, kPass2, kPack };
void BM_Stage(benchmark::State& state, Stage stage) {
  Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("no renderer (see stderr)");
    return;
  }
  if (auto ok = s->renderer->renderFrame(s->eye, s->plan.frame(0), 0); !ok) {
    state.SkipWithError(ok.error().c_str());
    return;
  }
  std::int64_t f = 1;
  for (auto _ : state) {
    std::expected<void, std::string> ok;
    if (stage == Stage::kPass1) ok = s->renderer->renderDesired(s->eye);
    if (stage == Stage::kPass2) ok = s->renderer->renderProjectors();
    if (stage == Stage::kPack) ok = s->renderer->pack(s->plan.frame(f), f);
    glFinish();
    if (!ok) state.SkipWithError(ok.error().c_str());
    ++f;
  }
  report(state, *s);
}

BENCHMARK_CAPTURE(BM_Stage, pass1_scene_and_surface_depth, Stage::kPass1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Stage, pass2_and_composite_5_projectors, Stage::kPass2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Stage, packing_5_projectors, Stage::kPack)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TwoPass)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_JobDrawing)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_SceneAgainPerProjector)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_SceneFromEachProjector)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace procam::render::test
