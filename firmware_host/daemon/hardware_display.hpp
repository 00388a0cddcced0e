#pragma once
// The run stage of hardware mode with a calibration and a model: unit::DisplayPipeline renders
// the content for the viewer (the unit file's viewer: fixed at viewer.position_m, or tracked over
// UDP, docs/tracker.md) onto the surface model, unit::DisplayFrameSource turns it into each
// frame's slot words with the hidden code planes, and the hardware unit's scanout threads show
// them. The hidden scanning's code sets go to the model's sparse update (SurfaceModel::update,
// as the simulated job's display stage does); a new surface goes to the display; a projector the
// update reports drifted is autocalibrated from its codes (unit::recoverProjectorPose), its pose
// set in the model and the display rebuilt with it.
//
// Threads, as the simulated job (docs/display_runtime.md): the frames are made in the unit's
// "render" task on the executive's worker thread (RunHooks::on_render through unit::RenderTask:
// released in frame N it makes frame N + 2), the EGL context current there and nowhere else
// while the run lasts. They go through a unit::DisplayFrameHandoff from which each projector's
// scanout thread takes exactly the frame it presents, never waiting; a frame not finished is a
// repeat (the projector keeps its last frame), counted. The model's update and autocalibration
// run in the diagnostics task on the same worker thread, so the model and the display need no
// lock.
#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/daemon/hardware_stages.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/surface_model/autocalibration.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "firmware_host/tracker/tracker_source.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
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
  bool model_updates = true;    // the hidden scanning's sets update the model
  bool autocalibration = true;  // a drifted projector is re-posed from its codes
  StageProgress progress;
  // Each event of the run as one line ("frame 312: drift of projector wall_north; ..."), when
  // it happens (render task / diagnostics task, worker thread). procamd logs them (info).
  StageProgress on_event;
  // Called in the render task for every frame it makes, before making it, with the EGL context
  // current (tests: viewer probes of the frame the unit is about to show, office events).
  std::function<void(std::int64_t frame, unit::DisplayPipeline& display, const unit::Gaze& gaze)>
      on_frame;
};

// One drift the model's update reported and what autocalibration made of it.
struct HardwareDriftEvent {
  std::int64_t frame = 0;  // frames into the display run, of the update that saw it
  int projector = -1;
  bool recovered = false;        // the pose was set in the model and the display rebuilt
  unit::PoseRecovery recovery;   // when recovered
  std::string error;             // when not: why
  std::int64_t rebuilt_at = -1;  // frames into the run when the rebuilt display drew first
};

struct HardwareDisplayResult {
  std::int64_t frames = 0;           // frames the unit ran
  std::uint64_t renders = 0;         // full GPU renders
  std::uint64_t packs = 0;           // frames packed
  std::uint64_t sets_decoded = 0;    // hidden code sets
  std::uint64_t model_updates = 0;   // updates that recomputed pixels
  std::uint64_t surfaces_shown = 0;  // surface versions given to the display (the first included)
  // The render task's hand-off (DisplayFrameHandoff::Counts over the run): frames published
  // (all projectors at once), projector frames the scanout threads took, asked for and not
  // there (repeats for want of a finished frame).
  std::uint64_t frames_published = 0, frames_taken = 0, frames_missing = 0;
  // The unit's own count over the run (UnitStats): projector frames shown and kept (a
  // missing frame, a request superseded or a busy hand-off).
  std::uint64_t presents = 0, present_repeats = 0;
  std::vector<HardwareDriftEvent> drifts;
  std::vector<int> drifted_cameras;   // reported by the update; not autocalibrated here
  unit::UnitCalibration calibration;  // in force at the end (recovered poses included)
  std::vector<std::string> events;    // the lines given to on_event, in order
  std::string markdown;
};

// The viewer of the unit file: FixedTracker at viewer.position_m when untracked, a UdpTracker
// on `udp_listen` (0.0.0.0:7800) when tracked.
std::expected<std::unique_ptr<unit::TrackerSource>, std::string> unitViewerTracker(
    const hw::UnitDescription& unit, const cli::HostPort& udp_listen);

std::expected<HardwareDisplayResult, std::string> displayOnUnit(
    unit::HardwareUnit& unit, sched::Clock& clock, const unit::UnitCalibration& calibration,
    unit::SurfaceModel& model, unit::TrackerSource& tracker, const HardwareDisplayOptions& options);

}  // namespace procam::host
