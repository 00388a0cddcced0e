#pragma once
// The shipped office scanned through the light transport, as the surface-model tests and their
// benchmark use it: the true devices stand in for a calibration, and each scan starts at a fixed
// frame so its figures do not depend on what ran before.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/sim_unit/sim_light_plane_capture.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/sim/installation.hpp"

namespace procam::unit::test {

inline std::filesystem::path sourceRoot() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}

// The shipped office with the person standing at the start of its path: a scan spans 42 frames
// per projector, and a walking person would smear it (change detection's job, not this test's).
struct Office {
  std::unique_ptr<hw::sim::OfficeWorld> world;
  std::unique_ptr<hw::sim::LightTransport> light;
  UnitCalibration calibration;
  vision::CodeSpec code;
  std::vector<vision::FrameTag> frames;

  static Office make() {
    auto inst = hw::sim::loadInstallationFile(
        (sourceRoot() / "hw" / "installations" / "office1998.yaml").string());
    if (!inst) throw std::runtime_error(inst.error());
    for (auto& o : inst->objects)
      if (o.name == "person") {
        o.position_mm = o.path.waypoints[0].position_mm;
        o.path = {};
      }
    auto world = hw::sim::OfficeWorld::create(std::move(*inst));
    if (!world) throw std::runtime_error(world.error());
    auto code = defaultScanCode((*world)->projector(0).model.size);
    if (!code) throw std::runtime_error(code.error());
    auto frames = vision::parseLayout(kFastScanLayout, *code);
    if (!frames) throw std::runtime_error(frames.error());
    Office o{std::move(*world), nullptr, {}, *code, *frames};
    o.light = std::make_unique<hw::sim::LightTransport>(*o.world);
    // The true devices stand in for the calibration engineer's result.
    for (int c = 0; c < o.world->cameraCount(); ++c) {
      const auto& d = o.world->camera(c);
      o.calibration.cameras.push_back({d.name, d.model, d.world_to_device, 0.0, true});
    }
    for (int p = 0; p < o.world->projectorCount(); ++p) {
      const auto& d = o.world->projector(p);
      o.calibration.projectors.push_back({d.name, d.model, d.world_to_device, 0.0, true});
    }
    return o;
  }

  // Scans from `first_frame` on: the captures' noise follows the frame, so each scan of the
  // tests has its own fixed frames and their figures do not depend on which tests ran before
  // (a filter, a shuffle).
  std::vector<CodeMaps> scan(const std::vector<int>& projectors, std::int64_t first_frame) {
    SimLightPlaneCapture capture(*light, first_frame);
    std::vector<CodeMaps> out;
    for (int p : projectors) {
      auto s = scanProjector(capture, p, code, frames);
      if (!s) throw std::runtime_error(s.error());
      for (int c = 0; c < static_cast<int>(s->cameras.size()); ++c)
        out.push_back({c, p, s->cameras[static_cast<std::size_t>(c)].col,
                       s->cameras[static_cast<std::size_t>(c)].row});
    }
    return out;
  }
  std::vector<int> allProjectors() const {
    std::vector<int> v;
    for (int p = 0; p < world->projectorCount(); ++p) v.push_back(p);
    return v;
  }

  DepthErrorReport depth(const SurfaceModel& model, int camera) {
    auto r = depthErrorInSimulation(*light, camera, model.worldPoints(camera));
    if (!r) throw std::runtime_error(r.error());
    return *r;
  }
};

}  // namespace procam::unit::test
