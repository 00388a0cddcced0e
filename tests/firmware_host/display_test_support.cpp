#include "tests/firmware_host/display_test_support.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "firmware_host/display/display_packing.hpp"
#include "firmware_host/ground_truth/display_true_surface.hpp"
#include "hw/unit_description.hpp"
#include "sched/plan_builder.hpp"

namespace procam::unit::test {

std::string repoPath(const std::string& relative) {
  const char* root = std::getenv("PROCAM_SOURCE_DIR");
  return (std::filesystem::path(root ? root : ".") / relative).string();
}

std::expected<Office, std::string> loadOffice() {
  Office o;
  auto inst = hw::sim::loadInstallationFile(repoPath("hw/installations/office1998.yaml"));
  if (!inst) return std::unexpected(inst.error());
  auto unit = hw::loadUnitFile(repoPath("hw/units/default.yaml"));
  if (!unit) return std::unexpected(unit.error());
  // default.yaml is office1998.yaml with every device simulated (its own comment): the same
  // devices under another unit name, so the devices are checked and the name is taken as given.
  inst->unit = unit->name;
  if (auto ok = hw::sim::checkAgainstUnit(*inst, *unit); !ok) return std::unexpected(ok.error());
  auto plan = sched::buildPlan(unit->plan, unit->timing);
  if (!plan) return std::unexpected(plan.error());
  auto surface = trueSurfaceMesh(*inst);
  if (!surface) return std::unexpected(surface.error());
  o.installation = *inst;
  o.unit = std::move(*unit);
  o.plan = std::move(*plan);
  o.surface = std::move(*surface);
  auto world = hw::sim::OfficeWorld::create(std::move(*inst));
  if (!world) return std::unexpected(world.error());
  o.world = std::move(*world);
  o.light = std::make_unique<hw::sim::LightTransport>(*o.world, &rendererPlaneWord);
  for (int i = 0; i < o.world->projectorCount(); ++i) {
    const auto& p = o.world->projector(i);
    o.calibration.projectors.push_back({p.name, p.model, p.world_to_device, 0.0, true});
  }
  for (int i = 0; i < o.world->cameraCount(); ++i) {
    const auto& c = o.world->camera(i);
    o.calibration.cameras.push_back({c.name, c.model, c.world_to_device, 0.0, true});
  }
  return o;
}

render::EglContext* sharedContext(std::string* why) {
  static std::string error;
  static std::unique_ptr<render::EglContext> ctx = [] {
    auto c = render::EglContext::create();
    if (!c) {
      error = c.error();
      return std::unique_ptr<render::EglContext>();
    }
    return std::move(*c);
  }();
  if (why != nullptr) *why = error;
  return ctx.get();
}

cv::Mat smoothPicture(cv::Size size, int lo, int hi) {
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double u = double(x) / size.width, v = double(y) / size.height;
      const double c[3] = {0.5 + 0.4 * std::sin(2 * M_PI * (1.3 * u + 0.4 * v)),
                           0.5 + 0.4 * std::cos(2 * M_PI * (0.7 * u - 1.1 * v)),
                           0.3 + 0.6 * u * (1 - v)};
      for (int k = 0; k < 3; ++k)
        img.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<std::uint8_t>(lo + (hi - lo) * c[k]);
    }
  return img;
}

}  // namespace procam::unit::test
