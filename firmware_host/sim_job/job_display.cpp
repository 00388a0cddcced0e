// The run stage: the unit displays the test card to the walking viewer with the GPU renderer
// while it keeps scanning with the code planes hidden in each frame's pattern pair; every decoded
// set goes to the surface model's sparse update. At 15 % of the run the board on the desk moves
// (the model and the display must follow), at 55 % a projector is turned by a degree (change
// detection reports a drift and autocalibration re-estimates its pose from the codes, with no
// board). The viewer's image is measured against the desired image at points of the walk.
//
// Threads: SimUnit::run makes this thread the executive's real-time thread. The frames are made
// in the unit's render task, on the executive's worker thread (DESIGN.md), by packing the last
// finished drawing with each frame's code planes; the drawings themselves, a new surface's
// blend masks and display rebuilds run on a drawing lane, model updates on a model lane
// (unit::SeatedLane: each a core of the unit's on the charged clock). The frames go through a
// lock-free hand-off from which the present task's frame source only takes the words of the
// frame it presents. On the free clock compute takes no simulated time, so the timing figures
// are the task table's; on the charged clock they are what the work took. Every thread here
// is seated on the lockstep clock, so the job's own bookkeeping (events, stage times) is never
// touched by two of them at once.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>

#include "firmware_host/daemon/numbers_text.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/daemon/test_card.hpp"
#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_gl_thread.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/ground_truth/depth_truth.hpp"
#include "firmware_host/sim_job/job_console.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "firmware_host/sim_job/viewer_probe.hpp"
#include "firmware_host/sim_unit/tracker_walking.hpp"
#include "firmware_host/surface_model/autocalibration.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/surface_model/plane_scan.hpp"
#include "render/egl_context.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::host {
namespace {

constexpr double kDesktopDistanceMm = 2000;
const cv::Vec3d kGazeTarget(1524, 3048, 1200);  // the north wall above the desk and board
constexpr double kBoardShiftMm = 150;           // along the desk (x)
constexpr double kKnockDeg = 1.0;
// The head-locked desktop follows the head: redraw when it moved this far (the walking viewer
// moves about 4 mm a frame, so every 25 frames or so), else when the surface or the display
// changed, and at least every --render-every frames. Between drawings the desktop lags the head
// by up to this much; what the cameras decode does not depend on it (the hidden pairs cancel the
// picture) and neither do the viewer figures (each probe draws afresh).
constexpr double kRerenderMoveMm = 100;

// Depth RMS over one installation surface, all cameras (NaN when no camera sees it).
double surfaceRms(unit::SurfaceModel& model, hw::sim::LightTransport& light,
                  const std::string& surface) {
  sched::UnchargedScope truth;  // the simulation's measure, not the unit's work
  double sum = 0;
  std::size_t n = 0;
  for (int cam = 0; cam < static_cast<int>(model.calibration().cameras.size()); ++cam) {
    auto rep = unit::depthErrorInSimulation(light, cam, model.worldPoints(cam));
    if (!rep) continue;
    for (const auto& s : rep->surfaces)
      if (s.surface == surface) {
        sum += s.rms_mm * s.rms_mm * static_cast<double>(s.pixels);
        n += s.pixels;
      }
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : std::nan("");
}

// The share of one surface's pixels (all cameras, as the truth sees it now) where the model has
// a point: the RMS above is over those only, so a model that left the changed part of a surface
// empty would read as correct; this says how much of it the figure covers.
double surfaceCoverage(unit::SurfaceModel& model, hw::sim::LightTransport& light,
                       const std::string& surface) {
  sched::UnchargedScope truth;
  std::size_t modelled = 0, seen = 0;
  const auto& scene = light.world().scene();
  for (int cam = 0; cam < static_cast<int>(model.calibration().cameras.size()); ++cam) {
    auto rep = unit::depthErrorInSimulation(light, cam, model.worldPoints(cam));
    if (!rep) continue;
    const cv::Mat& ids = light.trueSurfaces(cam);
    for (int y = 0; y < ids.rows; ++y)
      for (int x = 0; x < ids.cols; ++x)
        if (scene.surfaceName(ids.at<int>(y, x)) == surface) {
          ++seen;
          if (std::isfinite(rep->error_mm.at<float>(y, x))) ++modelled;
        }
  }
  return seen ? static_cast<double>(modelled) / static_cast<double>(seen) : 0.0;
}

// How long the viewer waited for a picture: per drawing, from the frame whose gaze it was drawn
// for to the first frame packed from it (the drawing lane's time and the wait for the lane).
std::string redrawLatency(const unit::DisplayFrameSource::Counts& fc) {
  std::vector<std::int64_t> l = fc.redraw_latency_frames;
  if (l.empty()) return {};
  std::sort(l.begin(), l.end());
  const auto at = [&](double q) {
    return static_cast<double>(l[std::min(l.size() - 1, static_cast<std::size_t>(q * l.size()))]);
  };
  return formatNumbers(
      "Drawings run on a lane of their own; redraw latency (the frame of the gaze a drawing is "
      "for to the first frame packed from it) p50 %.0f, p99 %.0f, max %.0f frames over %.0f "
      "drawings; %.0f frames waited for the first drawing.\n\n",
      at(0.5), at(0.99), static_cast<double>(l.back()), static_cast<double>(l.size()),
      static_cast<double>(fc.before_first_drawing));
}

struct Events {
  std::int64_t move_at = -1, knock_at = -1;
  bool moved = false, knocked = false;
  std::int64_t model_correct_at = -1, display_correct_at = -1;
  std::int64_t drift_seen_at = -1, autocalibrated_at = -1, psnr_back_at = -1;
  double board_rms_before = 0, board_rms_after_move = 0, board_rms_recovered = 0;
  double board_cover_before = 0, board_cover_recovered = 0;  // surfaceCoverage
  double psnr_before_knock = 0, psnr_after_knock = 0, psnr_recovered = 0;
  unit::PoseRecovery recovery;
  int knocked_projector = -1;
  std::optional<unit::Gaze> knock_gaze;  // the viewer's eye when the projector was turned
  std::vector<std::string> log;
  // The unit as it stood before the knock (the projector's true pose, the calibration and the
  // surface shown), to measure at a recovery probe what the viewer would see at that frame had
  // the projector not moved: the walking person changes the figure from frame to frame by more
  // than the 1 dB the recovery is judged by (docs/procamd.md).
  vision::Pose world_pose_before;
  std::optional<unit::UnitCalibration> calib_before;
  std::shared_ptr<const unit::PublishedSurface> surface_before;
  double psnr_unmoved = 0;  // at the recovery probe, the projector where it was
  // The first probe within 1 dB of the figure at the knock (another moment of the walk).
  std::int64_t psnr_back_strict_at = -1;
  double psnr_strict = 0;
};

}  // namespace

std::expected<void, std::string> runDisplayStage(JobContext& c) {
  const double t0 = c.wallSeconds();
  auto& world = c.unit->world();
  auto& calib = *c.calibration;
  auto& model = *c.model;

  auto egl = render::EglContext::create();
  if (!egl) return std::unexpected("run: EGL: " + egl.error());
  unit::DisplayOptions dopt;
  // The simulated eye is ray cast on the CPU per pixel: 320x240 keeps a probe to seconds.
  dopt.eye_size = {320, 240};
  dopt.shading.lit = false;  // the card carries its own shading
  auto made = unit::DisplayPipeline::create(**egl, calib, c.unit->plan(), dopt);
  if (!made) return std::unexpected("run: display: " + made.error());
  std::unique_ptr<unit::DisplayPipeline> display = std::move(*made);
  std::uint64_t shown_version = 0;
  auto surface = model.surface();
  if (!surface) return std::unexpected("run: the model has no surface");
  if (auto r = display->setSurface(surface->mesh); !r) return std::unexpected("run: " + r.error());
  shown_version = surface->version;
  const cv::Mat card = makeTestCard(dopt.eye_size);
  if (auto r = display->setDesktop(card, kDesktopDistanceMm); !r)
    return std::unexpected("run: " + r.error());
  auto tracker = unit::WalkingViewerTracker::create(world);
  if (!tracker) return std::unexpected("run: tracker: " + tracker.error());
  ViewerProbe probe(world, *display, card, kDesktopDistanceMm, /*frames=*/2);
  StageTimes times;  // where the run's wall time goes (the report's table)

  // Codes decoded while displaying, waiting for the model (worker -> this thread, lockstep).
  std::deque<unit::CodeMaps> pending;
  // The scan stage's decoding, so that the model's reference codes and these compare.
  const vision::DecodeOptions decode = scanOptions().decode;
  auto stream = unit::HiddenScanStream::forUnit(*c.unit, decode, [&](const unit::DecodedSet& s) {
    if (model.maps(s.camera, s.projector) == nullptr) return;  // a pair the model does not use
    pending.push_back({s.camera, s.projector, s.maps->col.clone(), s.maps->row.clone()});
  });
  if (!stream) return std::unexpected("run: " + stream.error());

  const std::int64_t start = c.unit->nextFrame();
  const std::int64_t end = start + c.options.run_frames;
  Events ev;
  if (c.options.move_board) ev.move_at = start + c.options.run_frames * 3 / 20;
  if (c.options.knock_projector) ev.knock_at = start + c.options.run_frames * 11 / 20;
  ev.knocked_projector = 0;  // wall_north: the projector behind the board
  ev.board_rms_before = surfaceRms(model, c.unit->light(), "board.face");
  ev.board_cover_before = surfaceCoverage(model, c.unit->light(), "board.face");

  std::vector<ViewerFigures> walk;
  std::optional<BlendFigures> blend;
  std::string failure;
  const int probes = 2;
  std::vector<std::int64_t> probe_at;
  for (int i = 0; i < probes; ++i)
    probe_at.push_back(start + 8 + i * (ev.move_at - start - 8) / probes);

  auto gazeAt = [&](std::int64_t frame) -> std::optional<unit::Gaze> {
    auto eyes = tracker->eyeAt(world.clock().frameStart(frame));
    if (!eyes) return std::nullopt;
    return unit::Gaze{eyes->centre(), kGazeTarget};
  };
  auto psnrFrom = [&](const std::optional<unit::Gaze>& gaze, std::int64_t frame, bool uncorrected,
                      const std::optional<unit::DisplayFrameSource::Shown>& shown =
                          std::nullopt) -> std::optional<ViewerFigures> {
    if (!gaze) return std::nullopt;
    sched::UnchargedScope truth;  // the simulated eye: no unit computes it
    StageTimes::Scope timed(times, "viewer probes (PSNR)");
    auto fig = probe.measure(*gaze, frame, uncorrected, shown);
    if (!fig) {
      failure = "run: viewer probe: " + fig.error();
      return std::nullopt;
    }
    return std::move(*fig);
  };

  // One executive run for the whole stage (a new run would restart the frame lock, and the
  // captures of its warm-up would break the hidden code sets). Work is split by task, all but
  // the hand-over on the worker thread, so the model and the display need no lock:
  //  - the diagnostics task (every 30 frames): the model's sparse update from the sets decoded
  //    since, change and drift, autocalibration (CPU only);
  //  - the render task (every frame, the EGL context current while it runs): the office's
  //    events, the viewer probes, display rebuilds and the frame two frames ahead, published to
  //    the hand-off (unit::RenderTask says why two);
  //  - the present task's frame source (real-time thread, this one): the words of the frame it
  //    presents, taken from the hand-off without waiting; a frame not finished is a repeat.
  //
  // Frames (unit::DisplayFrameSource): the GPU draws the viewer's picture when the surface or
  // the display changed, when the head moved kRerenderMoveMm, and at least every render_every
  // frames; every frame packs the last picture on the CPU with that frame's code planes (the
  // GPU packer's arithmetic, bit for bit), because the code planes change every frame while the
  // picture need not. On llvmpipe a full render costs about a second, a CPU packing milliseconds.
  std::int64_t rendered_frame = -1;
  // The drawings and the display's changes (a new surface's blend masks) run on a lane of their
  // own, a core of the unit's (the GPU's work charged at its wall time): the render task only
  // packs the last finished drawing with each frame's code planes, so a drawing that takes
  // longer than a frame delays the picture, not the frame.
  unit::SeatedLane draw_lane(c.unit->clock());
  std::mutex gl_mutex;  // the EGL context: the lane's drawings, the worker's probes and rebuilds
  unit::FrameSourceOptions fso;
  fso.render_every = std::max<std::int64_t>(1, c.options.render_every);
  fso.rerender_move_mm = kRerenderMoveMm;
  fso.async = {&draw_lane, egl->get(), &gl_mutex, &c.unit->clock()};
  unit::DisplayFrameSource source(
      *display,
      [&](sched::TimePoint t) -> std::optional<unit::Gaze> {
        auto eyes = tracker->eyeAt(t);
        if (!eyes) return std::nullopt;
        return unit::Gaze{eyes->centre(), kGazeTarget};
      },
      fso);
  unit::DisplayFrameHandoff handoff(display->projectorCount());
  // Wall time of each side, for the report: the render task's per frame made, the present
  // side's per projector frame taken (this thread; no allocation, no lock).
  struct WallTimes {
    std::int64_t calls = 0;
    double total_s = 0, max_s = 0;
    void add(double s) {
      ++calls;
      total_s += s;
      max_s = std::max(max_s, s);
    }
  } render_wall, take_wall;
  std::int64_t next_probe = 0;
  int recovery_probes = 0;                   // each probe costs seconds of rendering
  std::atomic<bool> rebuild_display{false};  // set by the model's lane
  // A display rebuilt on the drawing lane (its surface's version), and the pipelines it
  // replaced, kept for the drawings queued with them.
  std::mutex rebuilt_mu;
  unit::Stamped<std::unique_ptr<unit::DisplayPipeline>> rebuilt;
  std::uint64_t rebuilt_version = 0;
  std::string rebuilt_error;
  std::vector<std::unique_ptr<unit::DisplayPipeline>> retired;
  std::int64_t recovery_probe_at = -1;

  // The model's lane (a core of the unit's): updates, change detection and autocalibration from
  // the sets decoded since the last one. What it changes (the model's surface, a projector's
  // pose, the display rebuild it asks for) the render task looks at only from the update's end
  // in unit time on (model_visible_at); the lane's failures reach the run through model_failure.
  unit::SeatedLane model_lane(c.unit->clock());
  std::atomic<std::int64_t> model_visible_at{0};
  std::mutex model_failure_mu;
  std::string model_failure;
  auto updateModel = [&](const std::vector<unit::CodeMaps>& maps,
                         const std::int64_t at) -> std::expected<void, std::string> {
    StageTimes::Scope timed(times, "model update, change detection, autocalibration");
    auto up = model.update(maps);
    if (!up) return std::unexpected("run: model update: " + up.error());
    for (int j : up->held_projectors)
      ev.log.push_back(
          formatNumbers("frame %.0f: codes of projector %.0f held (they disagree with the "
                        "model over most of its view, not as one drift)",
                        static_cast<double>(at - start), j));
    std::size_t px = 0;
    for (auto n : up->updated_pixels) px += n;
    if (px > 0)
      ev.log.push_back(
          formatNumbers("frame %.0f: model update, %.0f pixels recomputed, surface v%.0f",
                        static_cast<double>(at - start), static_cast<double>(px),
                        static_cast<double>(up->version)));
    if (ev.moved && ev.model_correct_at < 0 && px > 0) {
      const double rms = surfaceRms(model, c.unit->light(), "board.face");
      if (rms <= std::max(1.5 * ev.board_rms_before, ev.board_rms_before + 1.0)) {
        ev.model_correct_at = at;
        ev.board_rms_recovered = rms;
        ev.board_cover_recovered = surfaceCoverage(model, c.unit->light(), "board.face");
      }
    }
    for (int j : up->drifted_projectors) {
      if (ev.drift_seen_at < 0) ev.drift_seen_at = at;
      std::vector<unit::CodeMaps> mine;
      for (const auto& m : maps)
        if (m.projector == j) mine.push_back(m);
      auto rec = unit::recoverProjectorPose(model, j, mine);
      if (!rec) {
        ev.log.push_back("autocalibration of projector " + std::to_string(j) +
                         " failed: " + rec.error());
        continue;
      }
      // Codes that disagree with the new pose (planes of the old pose in a set shown while it
      // turned) stay out of the model; they come back with the pair's next set.
      std::vector<std::size_t> dropped;
      auto kept = unit::codesAgreeingWithPose(model, j, mine, rec->world_to_device,
                                              std::max(1.5, 3 * rec->rms_px), &dropped);
      if (!kept) return std::unexpected("run: autocalibration: " + kept.error());
      if (auto r = model.setProjectorPose(j, rec->world_to_device, *kept); !r)
        return std::unexpected("run: autocalibration: " + r.error());
      std::size_t dropped_codes = 0;
      for (auto n : dropped) dropped_codes += n;
      calib.projectors[static_cast<std::size_t>(j)].world_to_device = rec->world_to_device;
      rebuild_display = true;
      if (j == ev.knocked_projector) {
        ev.autocalibrated_at = at;
        ev.recovery = *rec;
      }
      ev.log.push_back(
          formatNumbers("frame %.0f: drift of projector %.0f; autocalibration moved it by "
                        "%.2f degree, %.1f mm (%.0f inliers",
                        static_cast<double>(at - start), j, rec->rotation_change_deg,
                        rec->centre_change_mm, static_cast<double>(rec->inliers)) +
          formatNumbers(", %.0f codes off the new pose left out)",
                        static_cast<double>(dropped_codes)));
    }
    return {};
  };

  // Frame source (this thread): events and probes at the frame they are due, then the frame.
  auto beforeFrame = [&](std::int64_t now) -> std::expected<void, std::string> {
    if (takeReloadRequest()) {
      // What can change while the unit runs is read again and checked; a plan or device change
      // needs a restart, and the running configuration stays in force when the file is bad.
      auto reloaded = hw::loadUnitFile(c.options.unit_file);
      if (!reloaded)
        ev.log.push_back("SIGHUP: " + reloaded.error() + " (kept the running configuration)");
      else if (reloaded->cameras.size() != c.unit_desc.cameras.size() ||
               reloaded->projectors.size() != c.unit_desc.projectors.size())
        ev.log.push_back("SIGHUP: " + c.options.unit_file +
                         " now describes other devices: takes effect at the next start");
      else {
        c.unit_desc.viewer = reloaded->viewer;
        ev.log.push_back("SIGHUP: " + c.options.unit_file + " reloaded");
      }
    }
    // What the model's lane changed, from the end of its update in unit time on.
    const bool model_visible = sched::toNanos(c.unit->clock().now()) >= model_visible_at.load();
    if (model_visible && rebuild_display) {
      // A pipeline for the new calibration, made whole (content and surface) on the drawing
      // lane after its queued work; the frames go on from the old one until it is there.
      rebuild_display = false;
      draw_lane.post([&, calibrated = calib, sfc = model.surface()] {
        StageTimes::Scope timed(times, "display rebuild after autocalibration");
        std::unique_ptr<unit::DisplayPipeline> pipeline;
        auto built = unit::runGpuWork(**egl, gl_mutex, [&]() -> std::expected<void, std::string> {
          auto p = unit::DisplayPipeline::create(**egl, calibrated, c.unit->plan(), dopt);
          if (!p) return std::unexpected(p.error());
          if (auto r = (*p)->setDesktop(card, kDesktopDistanceMm); !r) return r;
          if (sfc)
            if (auto r = (*p)->setSurface(sfc->mesh); !r) return r;
          pipeline = std::move(*p);
          return {};
        });
        std::lock_guard lock(rebuilt_mu);
        if (!built) {
          rebuilt_error = "run: display rebuild: " + built.error();
          return;
        }
        rebuilt = {std::move(pipeline), c.unit->clock().now()};
        rebuilt_version = sfc ? sfc->version : 0;
      });
    }
    {
      std::lock_guard lock(rebuilt_mu);
      if (!rebuilt_error.empty()) return std::unexpected(rebuilt_error);
      if (rebuilt.value && rebuilt.readyBy(c.unit->clock().now())) {
        // Drawings already queued hold the old pipeline: it stays until the run ends.
        retired.push_back(std::move(display));
        display = std::move(rebuilt.value);
        rebuilt = {};
        probe.setDisplay(*display);
        source.setDisplay(*display);
        shown_version = rebuilt_version;
        if (ev.autocalibrated_at >= 0 && ev.psnr_back_at < 0) recovery_probe_at = now;
      }
    }
    if (auto sfc = model.surface(); model_visible && sfc && sfc->version != shown_version) {
      // On the drawing lane, before its next drawing (the render task goes on packing).
      if (auto r = source.changeDisplay([sfc, &times](unit::DisplayPipeline& d) {
            StageTimes::Scope timed(times, "new surface to the display (blend masks)");
            return d.setSurface(sfc->mesh);
          });
          !r)
        return std::unexpected("run: " + r.error());
      shown_version = sfc->version;
      if (ev.moved && ev.model_correct_at >= 0 && ev.display_correct_at < 0)
        ev.display_correct_at = now;
    }
    if (!blend && now >= start + 4) {
      if (auto gaze = gazeAt(now)) {
        StageTimes::Scope timed(times, "blend probe");
        sched::UnchargedScope truth;
        auto b = probe.blend(*gaze, now);
        if (!b) return std::unexpected("run: blend probe: " + b.error());
        blend = std::move(*b);
      }
    }
    if (next_probe < probes && now >= probe_at[static_cast<std::size_t>(next_probe)]) {
      // Also what the display shows now: the last drawing packed, for the gaze of its frame.
      if (auto f = psnrFrom(gazeAt(now), now, true, source.lastPacked(0)))
        walk.push_back(std::move(*f));
      ++next_probe;
    }
    if (ev.move_at >= 0 && !ev.moved && now >= ev.move_at) {
      sched::UnchargedScope physics;  // someone moves the board
      const auto& scene = world.scene();
      vision::Pose pose = scene.objectPose(scene.objectIndex("board"));
      pose.T[0] += kBoardShiftMm;
      if (auto r = world.moveObject("board", pose); !r) return std::unexpected("run: " + r.error());
      ev.moved = true;
      ev.move_at = now;
      ev.board_rms_after_move = surfaceRms(model, c.unit->light(), "board.face");
      ev.log.push_back(
          formatNumbers("frame %.0f: the board moved %.0f mm along the desk (model RMS on the "
                        "board now %.1f mm)",
                        static_cast<double>(now - start), kBoardShiftMm, ev.board_rms_after_move));
    }
    if (ev.knock_at >= 0 && !ev.knocked && now >= ev.knock_at) {
      sched::UnchargedScope physics;  // someone knocks a projector
      // Before, just after and on recovery from the eye position of the knock: the walking
      // viewer's PSNR changes with where they stand by more than the 1 dB the figure asks for.
      ev.knock_gaze = gazeAt(now);
      if (auto f = psnrFrom(ev.knock_gaze, now, false)) ev.psnr_before_knock = f->corrected.psnr_db;
      const int j = ev.knocked_projector;
      vision::Pose p = world.projector(j).world_to_device;
      const cv::Matx33d turn =
          vision::Pose::fromRodrigues({0, kKnockDeg * CV_PI / 180.0, 0}, {0, 0, 0}).R;
      p.R = turn * p.R;
      p.T = turn * p.T;  // turned about its own centre: the centre stays where it was
      ev.world_pose_before = world.projector(j).world_to_device;
      ev.calib_before = calib;
      ev.surface_before = model.surface();
      world.setProjectorPose(j, p);
      ev.knocked = true;
      ev.knock_at = now;
      if (auto f = psnrFrom(ev.knock_gaze, now, false)) ev.psnr_after_knock = f->corrected.psnr_db;
      ev.log.push_back(formatNumbers("frame %.0f: projector ", static_cast<double>(now - start)) +
                       world.projector(j).name +
                       formatNumbers(" turned by %.1f degree; viewer PSNR %.1f -> %.1f dB",
                                     kKnockDeg, ev.psnr_before_knock, ev.psnr_after_knock));
    }
    if (recovery_probe_at >= 0 && now >= recovery_probe_at && recovery_probes < 3) {
      sched::UnchargedScope truth;  // the same frame had the projector not moved
      ++recovery_probes;
      recovery_probe_at = -1;
      // The same frame as the unit would have shown it with the projector never moved
      // (simulation only: its true pose back for the look, the display of the knock).
      const int j = ev.knocked_projector;
      const vision::Pose knocked = world.projector(j).world_to_device;
      auto unmoved = unit::DisplayPipeline::create(**egl, *ev.calib_before, c.unit->plan(), dopt);
      if (!unmoved) return std::unexpected("run: display: " + unmoved.error());
      if (auto r = (*unmoved)->setSurface(ev.surface_before->mesh); !r)
        return std::unexpected("run: " + r.error());
      if (auto r = (*unmoved)->setDesktop(card, kDesktopDistanceMm); !r)
        return std::unexpected("run: " + r.error());
      world.setProjectorPose(j, ev.world_pose_before);
      probe.setDisplay(**unmoved);
      auto f_unmoved = psnrFrom(ev.knock_gaze, now, false);
      world.setProjectorPose(j, knocked);
      probe.setDisplay(*display);
      if (f_unmoved) ev.psnr_unmoved = f_unmoved->corrected.psnr_db;
      if (auto f = psnrFrom(ev.knock_gaze, now, false)) {
        ev.psnr_recovered = f->corrected.psnr_db;
        ev.log.push_back(
            formatNumbers("frame %.0f: viewer PSNR %.1f dB from the eye of the knock; "
                          "%.1f dB had the projector not moved",
                          static_cast<double>(now - start), f->corrected.psnr_db, ev.psnr_unmoved));
        // Judged against the same frame unmoved: the figure at the knock was another moment
        // of the walk.
        const double reference = f_unmoved ? ev.psnr_unmoved : ev.psnr_before_knock;
        if (ev.psnr_back_at < 0 && f->corrected.psnr_db >= reference - 1.0) ev.psnr_back_at = now;
        // And against the figure at the knock itself, the literal "before".
        if (ev.psnr_back_strict_at < 0 && f->corrected.psnr_db >= ev.psnr_before_knock - 1.0) {
          ev.psnr_back_strict_at = now;
          ev.psnr_strict = f->corrected.psnr_db;
        }
        if (ev.psnr_back_at < 0 || ev.psnr_back_strict_at < 0)
          recovery_probe_at = now + 60;  // the surface may still be catching up
      }
    }
    return {};
  };

  unit::RunHooks hooks;
  // The capture task only keeps each capture (its image is already the capture's own copy);
  // the decode task decodes what was kept, in order. A decode task that falls this far behind
  // drops the oldest (the pair's set restarts, as after a lost frame).
  constexpr std::size_t kMaxQueuedCaptures = 16;
  std::deque<unit::MatchedCapture> to_decode;
  std::uint64_t decode_dropped = 0;
  hooks.on_capture = [&](const unit::MatchedCapture& m) {
    if (to_decode.size() == kMaxQueuedCaptures) {
      to_decode.pop_front();
      ++decode_dropped;
    }
    to_decode.push_back(m);
  };
  // A set's heavier steps wait for what is left of a decode run's budget (hidden_scan_stream.hpp).
  // A signal ends the run after the frame in progress (and the report says where).
  hooks.stop = stopRequested;
  hooks.on_decode = [&](const unit::DecodeRun& run) {
    StageTimes::Scope timed(times, "hidden-scan decode");
    for (; !to_decode.empty(); to_decode.pop_front()) stream->accept(to_decode.front());
    stream->runQueued(*run.clock, run.budget_end);
  };
  hooks.on_diagnostics = [&](const unit::UnitStats&) {
    if (!failure.empty() || stopRequested()) return;
    c.progress.count("run", "frame", rendered_frame - start, end - start);
    // One update at a time: the sets decoded meanwhile wait for the next.
    if (pending.empty() || !model_lane.idle()) return;
    auto maps = std::make_shared<std::vector<unit::CodeMaps>>(pending.begin(), pending.end());
    pending.clear();
    model_visible_at.store(sched::toNanos(sched::TimePoint::max()));
    model_lane.post([&, maps, at = rendered_frame] {
      if (auto r = updateModel(*maps, at); !r) {
        std::lock_guard lock(model_failure_mu);
        if (model_failure.empty()) model_failure = r.error();
      }
      model_visible_at.store(sched::toNanos(c.unit->clock().now()));
    });
  };
  using WallClock = std::chrono::steady_clock;
  hooks.on_render = [&](const unit::RenderRequest& req) {
    // After an error or a stop nothing more is drawn: the projectors keep their last frame.
    if (!failure.empty() || stopRequested()) return;
    const auto w0 = WallClock::now();
    rendered_frame = req.frame;
    {
      std::lock_guard lock(model_failure_mu);
      if (!model_failure.empty()) {
        failure = model_failure;
        return;
      }
    }
    {
      std::lock_guard gl_lock(gl_mutex);
      auto gl = unit::GlContextScope::enter(**egl);
      if (!gl) {
        failure = "run: EGL on the render task's thread: " + gl.error();
        return;
      }
      if (auto r = beforeFrame(req.frame); !r) {
        failure = r.error();
        return;
      }
    }
    {
      StageTimes::Scope timed(times, "frames: GPU draws and CPU packing");
      if (auto r = source.render(req, handoff); !r) failure = "run: display: " + r.error();
    }
    render_wall.add(std::chrono::duration<double>(WallClock::now() - w0).count());
  };
  hooks.frame_source = [&](const unit::FrameRequest& req) -> cv::Mat {
    const auto w0 = WallClock::now();
    cv::Mat words = handoff.take(req.projector, req.frame);
    take_wall.add(std::chrono::duration<double>(WallClock::now() - w0).count());
    return words;
  };

  // The diagnostics console, when procamd serves one (--console): it sees the run through the
  // hooks and reads the display and model only inside them.
  if (c.options.live_console != nullptr)
    hooks = c.options.live_console->wrap(*c.unit, std::move(hooks),
                                         {[&] { return display.get(); }, &model, end - start});
  // The first picture before the run (the unit's start-up, as the setup above): the first frames
  // show it instead of waiting for the drawing lane's first drawing.
  for (std::int64_t f = start; f < start + (dopt.stereo ? 2 : 1); ++f)
    if (auto r = source.prime(f, world.clock().frameStart(f)); !r)
      return std::unexpected("run: display: " + r.error());
  const double run_t0 = c.wallSeconds();
  times.add("setup: EGL, display pipeline, tracker, stream, first drawing", run_t0 - t0);
  // The render task draws on the worker thread: this thread lets the context go for the run
  // and takes it back for the report's pictures.
  unit::releaseCurrentGlContext();
  auto ran = c.unit->run(end - start, hooks);
  if (ran) c.progress.count("run", "frame", c.unit->nextFrame() - start, end - start);
  // What the run's last capture task collected after the last decode task, and every step left.
  for (; !to_decode.empty(); to_decode.pop_front()) stream->accept(to_decode.front());
  stream->runQueued();
  model_lane.drain();
  source.finishDrawing();
  if (auto r = (*egl)->makeCurrent(); !r) return std::unexpected("run: EGL: " + r.error());
  if (!ran) return std::unexpected("run: " + ran.error());
  const double run_wall = c.wallSeconds() - run_t0;
  // What the hooks did not take: the executive, the drivers and the light transport's captures.
  times.add("executive, drivers, simulated captures", run_wall - times.total(), 0);
  const double pictures_t0 = c.wallSeconds();
  c.absorbRun(c.unit->stats().last_run);
  if (stopRequested())
    ev.log.push_back("stopped by a signal at frame " + std::to_string(rendered_frame - start));
  if (failure.empty()) failure = model_failure;
  if (!failure.empty()) return std::unexpected(failure);
  c.progress.update("run", "writing the report");

  // The report.
  std::string md;
  md += formatNumbers(
      "%.0f frames displayed (%.1f s of the unit's clock) to the walking viewer, eye image "
      "%.0fx%.0f; the test card on a desktop plane 2 m in front of the eye. %.1f s wall.\n\n",
      static_cast<double>(c.unit->nextFrame() - start),
      static_cast<double>(c.unit->nextFrame() - start) / 60.0, dopt.eye_size.width,
      dopt.eye_size.height, c.wallSeconds() - t0);
  md +=
      "Corrected PSNR is that of a drawing made for the eye's position at the frame; 'shown' that "
      "of the picture the display was packing then, drawn for where the eye was some frames "
      "before (the display redraws when the head has moved 100 mm, at the --render-every "
      "cadence or when the display changed, and a redraw takes frames of its own): the error "
      "the viewer sees until the next drawing. Both are normalised per pixel by the eye's "
      "white and black images; 'one gain' matches the corrected picture's raw eye image to the "
      "desired one with one gain and offset for the whole image, so blend seams and brightness "
      "errors count in it.\n\n"
      "| frame | eye (mm) | corrected PSNR (dB) | shown PSNR (dB) | shown drawn frames before | "
      "uncorrected PSNR (dB) | covered px | scanning on/off max (levels) | one gain PSNR (dB) |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& w : walk)
    md += formatNumbers("| %.0f | (%.0f, %.0f, %.0f) ", static_cast<double>(w.frame - start),
                        w.eye_mm[0], w.eye_mm[1], w.eye_mm[2]) +
          formatNumbers("| %.1f ", w.corrected.psnr_db) +
          (w.shown ? formatNumbers("| %.1f | %.0f ", w.shown->psnr_db,
                                   static_cast<double>(w.frame - w.shown_drawn_for))
                   : std::string("| - | - ")) +
          formatNumbers("| %.1f | %.0f | %.3f | %.1f |\n", w.uncorrected.psnr_db,
                        static_cast<double>(w.corrected.pixels), w.scanning.max_levels,
                        w.corrected_global.psnr_db);
  c.report.section("The viewer's image against the desired image", md);
  for (std::size_t i = 0; i < walk.size(); ++i) {
    auto r = c.report.picture(c.out, "viewer_" + std::to_string(i) + "_corrected.png",
                              walk[i].corrected_side_by_side,
                              "Position " + std::to_string(i) +
                                  ": what the viewer sees (left) and the desired image (right), "
                                  "two-pass correction");
    if (!r) return r;
    r = c.report.picture(c.out, "viewer_" + std::to_string(i) + "_uncorrected.png",
                         walk[i].uncorrected_side_by_side,
                         "Position " + std::to_string(i) + ": uncorrected single-pass projection");
    if (!r) return r;
  }
  if (blend) {
    const auto& b = blend->blended;
    std::string bm = formatNumbers(
        "White field as the viewer sees it, relative to the projectors' mean "
        "single light: over %.0f overlap pixels mean %.3f (p05 %.3f, p95 %.3f), "
        "%.1f %% within 10 %% of one",
        static_cast<double>(b.overlap_pixels), b.overlap_mean, b.overlap_p05, b.overlap_p95,
        100 * b.overlap_within_10pct);
    bm += formatNumbers(
        "; without blending the overlap mean is %.3f. Single-projector pixels: %.0f, mean "
        "%.3f.\n",
        blend->unblended.overlap_mean, static_cast<double>(b.single_pixels), b.single_mean);
    c.report.section("Blending", bm);
    if (auto r = c.report.picture(c.out, "overlap.png", blend->overlap,
                                  "Projectors lighting each eye pixel (grey 1, blue 2, red 3+)");
        !r)
      return r;
    for (int j = 0; j < display->projectorCount(); ++j) {
      const int ri = display->rendererIndex(j);
      if (ri < 0) continue;
      cv::Mat mask16 = display->renderer().blendMask16(ri);
      if (mask16.empty()) continue;
      const std::string name = calib.projectors[static_cast<std::size_t>(j)].name;
      if (auto r = c.report.picture(c.out, "blend_" + name + ".png", mask16,
                                    "Blend mask of " + name + " (16-bit alpha)");
          !r)
        return r;
    }
  }
  std::string changes;
  if (ev.moved) {
    changes += formatNumbers(
        "- The board moved %.0f mm at frame %.0f: model RMS on the board %.1f mm before, "
        "%.1f mm just after the move.\n",
        kBoardShiftMm, static_cast<double>(ev.move_at - start), ev.board_rms_before,
        ev.board_rms_after_move);
    if (ev.model_correct_at >= 0)
      changes +=
          formatNumbers(
              "- Model correct again (board RMS %.1f mm) after %.0f frames; the display "
              "showed the new surface %.0f frames after the move.",
              ev.board_rms_recovered, static_cast<double>(ev.model_correct_at - ev.move_at),
              static_cast<double>(
                  (ev.display_correct_at >= 0 ? ev.display_correct_at : ev.model_correct_at) -
                  ev.move_at)) +
          formatNumbers(
              " The model then had a point at %.0f %% of the board's pixels (%.0f %% before the "
              "move).\n",
              100 * ev.board_cover_recovered, 100 * ev.board_cover_before);
    else
      changes += "- The model was NOT correct again by the end of the run.\n";
  }
  if (ev.knocked) {
    changes += formatNumbers(
        "- Projector turned %.1f degree at frame %.0f: viewer PSNR %.1f dB before, "
        "%.1f dB after (these and the recovery's PSNR from the eye position of the "
        "knock).\n",
        kKnockDeg, static_cast<double>(ev.knock_at - start), ev.psnr_before_knock,
        ev.psnr_after_knock);
    if (ev.autocalibrated_at >= 0)
      changes +=
          formatNumbers(
              "- Drift seen after %.0f frames; autocalibration after %.0f frames (pose "
              "change %.2f degree, reprojection RMS %.2f px); ",
              static_cast<double>(ev.drift_seen_at - ev.knock_at),
              static_cast<double>(ev.autocalibrated_at - ev.knock_at),
              ev.recovery.rotation_change_deg, ev.recovery.rms_px) +
          formatNumbers("PSNR %.1f dB against %.1f dB at the same frame with the projector unmoved",
                        ev.psnr_recovered, ev.psnr_unmoved) +
          (ev.psnr_back_at >= 0 ? formatNumbers(", within 1 dB of it after %.0f frames",
                                                static_cast<double>(ev.psnr_back_at - ev.knock_at))
                                : std::string(", NOT back within 1 dB of it")) +
          (ev.psnr_back_strict_at >= 0
               ? formatNumbers("; within 1 dB of the %.1f dB at the knock after %.0f frames "
                               "(%.1f dB).\n",
                               ev.psnr_before_knock,
                               static_cast<double>(ev.psnr_back_strict_at - ev.knock_at),
                               ev.psnr_strict)
               : formatNumbers("; NOT within 1 dB of the %.1f dB at the knock by the last "
                               "probe.\n",
                               ev.psnr_before_knock));
    else
      changes += "- Autocalibration did NOT happen by the end of the run.\n";
  }
  times.add("report figures and pictures", c.wallSeconds() - pictures_t0);
  const auto& sc = stream->counters();
  changes += formatNumbers(
      "\nHidden scanning (in the decode task): %.0f captures decoded, %.0f invalid ones "
      "rejected, %.0f code sets completed, %.0f restarted; %.0f captures dropped waiting for "
      "the decode task.\n",
      static_cast<double>(sc.accepted), static_cast<double>(sc.rejected),
      static_cast<double>(sc.completed), static_cast<double>(sc.restarted),
      static_cast<double>(decode_dropped));
  changes += "\nEvents:\n\n";
  for (const auto& l : ev.log) changes += "- " + l + "\n";
  c.report.section("Following the office", changes);
  const auto& fc = source.counts();
  const auto hc = handoff.counts();
  c.report.section(
      "Where the run's time went",
      formatNumbers("%.1f s wall for the run stage (%.1f s in the executive's run).\n\n",
                    c.wallSeconds() - t0, run_wall) +
          formatNumbers(
              "Frames: %.0f packed on the CPU (%.1f s); %.0f full GPU drawings (%.1f s): ",
              static_cast<double>(fc.packs), fc.pack_s, static_cast<double>(fc.renders),
              fc.render_s) +
          formatNumbers(
              "%.0f for a new surface or display, %.0f because the viewer's head moved %.0f mm, "
              "%.0f on the %.0f-frame cadence. Between drawings every frame is the last "
              "drawing packed with its own code planes.\n\n",
              static_cast<double>(fc.renders_changed), static_cast<double>(fc.renders_moved),
              kRerenderMoveMm, static_cast<double>(fc.renders_cadence),
              static_cast<double>(fso.render_every)) +
          redrawLatency(fc) +
          formatNumbers(
              "The render task (worker thread) made %.0f frames two frames ahead, %.1f ms wall "
              "a frame on average, %.1f ms at most; ",
              static_cast<double>(render_wall.calls),
              render_wall.calls ? 1e3 * render_wall.total_s / render_wall.calls : 0.0,
              1e3 * render_wall.max_s) +
          formatNumbers(
              "the present task's frame source (real-time thread) took %.0f projector frames "
              "from the hand-off, %.2f us wall each on average, %.1f us at most; %.0f asked for "
              "and not finished (repeats).\n\n",
              static_cast<double>(hc.taken),
              take_wall.calls ? 1e6 * take_wall.total_s / take_wall.calls : 0.0,
              1e6 * take_wall.max_s, static_cast<double>(hc.missing)) +
          times.table(c.wallSeconds() - t0));
  return {};
}

}  // namespace procam::host
