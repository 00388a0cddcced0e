#pragma once
// The run stage of hardware mode with a calibration and a model: unit::DisplayPipeline renders
// the content for the viewer (the unit file's viewer: fixed at viewer.position_m, or tracked over
// UDP, docs/tracker.md) onto the surface model, unit::DisplayFrameSource turns it into each
// frame's slot words with the hidden code planes, and the hardware unit's present task hands
// them to the scanout threads. The hidden scanning's code sets go to the model's sparse update
// (SurfaceModel::update, as the simulated job's display stage does), and a new surface goes to
// the display.
//
// Threads: the hardware unit asks for frames on its scanout threads (one per projector). The
// EGL context is made current on whichever asks, under one lock, and released after each call,
// so every GL call happens on one thread at a time. The model's update runs in the diagnostics
// task (the executive's worker).
#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "firmware_host/host/hardware_stages.hpp"
#include "firmware_host/unit/display_pipeline.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "firmware_host/unit/surface_model.hpp"
#include "firmware_host/unit/tracker_source.hpp"
#include "sched/clock.hpp"

namespace procam::host {

struct HardwareDisplayOptions {
  std::int64_t frames = 600;
  std::int64_t render_every = 60;  // full renders at least every N frames (and on change/move)
  double rerender_move_mm = 100;   // and when the head moved this far
  // "" the test card on a head-locked desktop; an image (.png, .jpg) on the desktop; a 3D scene
  // in the world frame, millimetres (.obj, .ply, .gltf, .glb).
  std::filesystem::path content;
  double desktop_distance_mm = 2000;
  // Where the viewer looks (world mm); nullopt: the centre of the model's bounding box.
  std::optional<cv::Vec3d> look_at_mm;
  cv::Size eye_size{1024, 768};
  bool model_updates = true;  // the hidden scanning's sets update the model
  StageProgress progress;
  // Called once per frame before it is made, with the EGL context current (tests: viewer
  // probes of the frame the unit is about to show).
  std::function<void(std::int64_t frame, unit::DisplayPipeline& display, const unit::Gaze& gaze)>
      on_frame;
};

struct HardwareDisplayResult {
  std::int64_t frames = 0;           // frames the unit ran
  std::uint64_t renders = 0;         // full GPU renders
  std::uint64_t packs = 0;           // frames packed
  std::uint64_t sets_decoded = 0;    // hidden code sets
  std::uint64_t model_updates = 0;   // updates that recomputed pixels
  std::uint64_t surfaces_shown = 0;  // surface versions given to the display (the first included)
  std::string markdown;
};

// The viewer of the unit file: FixedTracker at viewer.position_m when untracked, a UdpTracker
// on `udp_listen` ("0.0.0.0:7800") when tracked.
std::expected<std::unique_ptr<unit::TrackerSource>, std::string> unitViewerTracker(
    const hw::UnitDescription& unit, const std::string& udp_listen);

std::expected<HardwareDisplayResult, std::string> displayOnUnit(
    unit::HardwareUnit& unit, sched::Clock& clock, const unit::UnitCalibration& calibration,
    unit::SurfaceModel& model, unit::TrackerSource& tracker, const HardwareDisplayOptions& options);

}  // namespace procam::host
