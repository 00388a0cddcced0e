#pragma once
// Shared by the display tests: the shipped office (hw/installations/office1998.yaml) with the
// simulated default unit (hw/units/default.yaml) and its slot plan, the simulation's true devices
// as the calibration, the installation's true geometry as the display surface, one EGL context,
// and a smooth test picture for the viewer's desktop.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"
#include "hw/unit_description.hpp"
#include "render/egl_context.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit::test {

std::string repoPath(const std::string& relative);

struct Office {
  hw::sim::Installation installation;
  hw::UnitDescription unit;
  sched::SlotPlan plan;
  std::unique_ptr<hw::sim::OfficeWorld> world;
  std::unique_ptr<hw::sim::LightTransport> light;  // reads renderer-packed frames
  UnitCalibration calibration;                     // the true devices
  render::Mesh surface;                            // the true geometry
};
// Loads everything; failures are test failures with the loader's message.
std::expected<Office, std::string> loadOffice();

// The process's EGL context; nullptr (and why) when EGL cannot start.
render::EglContext* sharedContext(std::string* why = nullptr);

// A smooth picture (gradients and slow waves, no hard edges), sRGB levels in [lo, hi].
cv::Mat smoothPicture(cv::Size size, int lo = 40, int hi = 235);

}  // namespace procam::unit::test
