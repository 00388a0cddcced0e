#include "firmware_host/daemon/hardware_display.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <deque>

#include <opencv2/imgcodecs.hpp>

#include "firmware_host/daemon/numbers_text.hpp"
#include "firmware_host/daemon/scan_projectors.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/daemon/test_card.hpp"
#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_gl_thread.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/tracker/tracker_fixed.hpp"
#include "firmware_host/tracker/tracker_udp.hpp"
#include "render/egl_context.hpp"
#include "render/mesh_io.hpp"
#include "vision/image_file.hpp"

namespace procam::host {
namespace {

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

cv::Vec3d boxCentre(const render::Mesh& m) {
  cv::Vec3d lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (const auto& p : m.positions)
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], static_cast<double>(p[i]));
      hi[i] = std::max(hi[i], static_cast<double>(p[i]));
    }
  return (lo + hi) * 0.5;
}

// What the display shows: a desktop image or a scene, read and checked before the GPU starts.
struct Content {
  cv::Mat desktop;
  std::optional<render::Mesh> scene;
};

std::expected<Content, std::string> loadContent(const HardwareDisplayOptions& o) {
  Content c;
  const std::string ext = lower(o.content.extension().string());
  if (o.content.empty()) {
    c.desktop = makeTestCard(o.eye_size);
  } else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    auto read = vision::readImageFile(o.content, cv::IMREAD_COLOR);
    if (!read) return std::unexpected("--content: " + read.error());
    c.desktop = std::move(*read);
    if (c.desktop.empty())
      return std::unexpected("--content " + o.content.string() +
                             ": not a readable image: expected a PNG or JPEG");
  } else if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") {
    auto m = render::loadMesh(o.content);
    if (!m) return std::unexpected("--content: " + m.error());
    c.scene = std::move(*m);
  } else {
    return std::unexpected("--content " + o.content.string() + ": extension '" + ext +
                           "': expected .png, .jpg (a desktop image) or .obj, .ply, .gltf, .glb "
                           "(a scene in the world frame, mm)");
  }
  return c;
}

// A pipeline for `calib` showing `content` (no surface yet): at the start and again after an
// autocalibration changed a projector's pose (the pipeline's projectors are fixed at creation).
std::expected<std::unique_ptr<unit::DisplayPipeline>, std::string> makeDisplay(
    const render::EglContext& egl, const unit::UnitCalibration& calib, const sched::SlotPlan& plan,
    const HardwareDisplayOptions& o, const Content& content) {
  unit::DisplayOptions dopt;
  dopt.eye_size = o.eye_size;
  if (!content.desktop.empty()) dopt.shading.lit = false;  // an image carries its own shading
  auto made = unit::DisplayPipeline::create(egl, calib, plan, dopt);
  if (!made) return std::unexpected("run: display: " + made.error());
  std::unique_ptr<unit::DisplayPipeline> display = std::move(*made);
  if (!content.desktop.empty()) {
    if (auto r = display->setDesktop(content.desktop, o.desktop_distance_mm); !r)
      return std::unexpected("run: " + r.error());
  } else if (auto r = display->setScene(*content.scene); !r) {
    return std::unexpected("run: " + r.error());
  }
  return display;
}

std::string projectorName(const unit::UnitCalibration& calib, int j) {
  if (j >= 0 && j < static_cast<int>(calib.projectors.size()))
    return calib.projectors[static_cast<std::size_t>(j)].name;
  return std::to_string(j);
}

}  // namespace

std::expected<std::unique_ptr<unit::TrackerSource>, std::string> unitViewerTracker(
    const hw::UnitDescription& unit, const cli::HostPort& udp_listen) {
  if (!unit.viewer.tracked) {
    auto f = unit::FixedTracker::fromUnit(unit);
    if (!f) return std::unexpected(unit.source_file + ": viewer: " + f.error());
    return std::make_unique<unit::FixedTracker>(std::move(*f));
  }
  unit::UdpTrackerConfig cfg;
  cfg.address = udp_listen.host;
  cfg.port = udp_listen.port;
  auto t = unit::UdpTracker::open(cfg);
  if (!t) return std::unexpected("tracker: " + t.error());
  return std::unique_ptr<unit::TrackerSource>(std::move(*t));
}

std::expected<HardwareDisplayResult, std::string> displayOnUnit(
    unit::HardwareUnit& hu, sched::Clock& clock, const unit::UnitCalibration& calibration,
    unit::SurfaceModel& model, unit::TrackerSource& tracker, const HardwareDisplayOptions& o) {
  auto surface = model.surface();
  if (!surface) return std::unexpected("run: the model has no surface: expected a scan first");
  auto content = loadContent(o);
  if (!content) return std::unexpected(content.error());
  const cv::Vec3d target = o.look_at_mm ? *o.look_at_mm : boxCentre(surface->mesh);

  HardwareDisplayResult res;
  res.calibration = calibration;  // autocalibration changes this copy, the model and the display
  auto egl = render::EglContext::create();
  if (!egl) return std::unexpected("run: EGL: " + egl.error());
  auto made = makeDisplay(**egl, res.calibration, hu.plan(), o, *content);
  if (!made) return std::unexpected(made.error());
  std::unique_ptr<unit::DisplayPipeline> display = std::move(*made);
  if (auto r = display->setSurface(surface->mesh); !r) return std::unexpected("run: " + r.error());
  res.surfaces_shown = 1;
  std::uint64_t shown_version = surface->version;

  auto* udp = dynamic_cast<unit::UdpTracker*>(&tracker);
  std::string gaze_error;
  auto gazeAt = [&](sched::TimePoint t) -> std::optional<unit::Gaze> {
    // A socket that fails leaves the tracker its last samples to predict from: said only when
    // no eye position comes of them.
    std::string poll_error;
    if (udp)
      if (auto polled = udp->poll(clock.now()); !polled) poll_error = polled.error();
    auto eyes = tracker.eyeAt(t);
    if (!eyes) {
      gaze_error = eyes.error();
      if (!poll_error.empty()) gaze_error += " (tracker input: " + poll_error + ")";
      return std::nullopt;
    }
    if (cv::norm(eyes->centre() - target) < 100) {
      gaze_error = formatNumbers("the viewer at (%.0f, %.0f, %.0f) mm is at the point looked at",
                                 eyes->centre()[0], eyes->centre()[1], eyes->centre()[2]);
      return std::nullopt;
    }
    return unit::Gaze{eyes->centre(), target};
  };
  unit::FrameSourceOptions fso;
  fso.render_every = std::max<std::int64_t>(1, o.render_every);
  fso.rerender_move_mm = o.rerender_move_mm;
  unit::DisplayFrameSource source(*display, gazeAt, fso);
  unit::DisplayFrameHandoff handoff(display->projectorCount());

  // Hidden scanning (worker thread: captures and diagnostics) -> the model.
  std::deque<unit::CodeMaps> pending;
  auto stream =
      unit::HiddenScanStream::forUnit(hu, scanOptions().decode, [&](const unit::DecodedSet& s) {
        ++res.sets_decoded;
        if (!o.model_updates || model.maps(s.camera, s.projector) == nullptr) return;
        pending.push_back({s.camera, s.projector, s.maps->col.clone(), s.maps->row.clone()});
      });
  if (!stream) return std::unexpected("run: " + stream.error());

  // Everything below runs on the executive's worker thread (render, capture and diagnostics
  // tasks, one at a time), so none of it needs a lock; requestStop() may be called from any.
  const std::int64_t start = hu.nextFrame();
  std::int64_t made_frame = start;  // the newest frame the render task made (events' time)
  std::string failure;              // the first error (stops the run)
  auto fail = [&](const std::string& why) {
    if (failure.empty()) failure = why;
    hu.requestStop();
  };
  auto event = [&](const std::string& line) {
    res.events.push_back(line);
    if (o.on_event) o.on_event(line);
  };
  bool rebuild_display = false;
  std::vector<std::size_t> awaiting_rebuild;  // drifts whose rebuilt display has not drawn yet

  // Diagnostics task: the sparse update; a drifted projector is re-posed from the codes it now
  // shows (the office did not move, the projector did), as the simulated job's updateModel.
  auto updateModel = [&]() -> std::expected<void, std::string> {
    if (pending.empty()) return {};
    std::vector<unit::CodeMaps> maps(pending.begin(), pending.end());
    pending.clear();
    auto up = model.update(maps);
    if (!up) return std::unexpected("run: model update: " + up.error());
    const std::int64_t at = made_frame - start;
    std::size_t px = 0;
    for (auto n : up->updated_pixels) px += n;
    if (px > 0) ++res.model_updates;
    for (int cam : up->drifted_cameras) {
      res.drifted_cameras.push_back(cam);
      event(formatNumbers("frame %.0f: drift of camera ", static_cast<double>(at)) +
            (cam >= 0 && cam < static_cast<int>(res.calibration.cameras.size())
                 ? res.calibration.cameras[static_cast<std::size_t>(cam)].name
                 : std::to_string(cam)) +
            " reported (its pairs kept; camera autocalibration is not run in hardware mode)");
    }
    for (int j : up->drifted_projectors) {
      HardwareDriftEvent d;
      d.frame = at;
      d.projector = j;
      const std::string name = projectorName(res.calibration, j);
      std::vector<unit::CodeMaps> mine;
      for (const auto& m : maps)
        if (m.projector == j) mine.push_back(m);
      if (!o.autocalibration) {
        d.error = "autocalibration is off";
      } else if (auto rec = unit::recoverProjectorPose(model, j, mine); !rec) {
        d.error = rec.error();
      } else {
        if (auto r = model.setProjectorPose(j, rec->world_to_device, mine); !r)
          return std::unexpected("run: autocalibration of projector " + name + ": " + r.error());
        res.calibration.projectors[static_cast<std::size_t>(j)].world_to_device =
            rec->world_to_device;
        d.recovered = true;
        d.recovery = *rec;
        rebuild_display = true;
        awaiting_rebuild.push_back(res.drifts.size());
      }
      if (d.recovered)
        event(formatNumbers("frame %.0f: drift of projector ", static_cast<double>(at)) + name +
              formatNumbers("; autocalibration moved it by %.2f degree, %.1f mm (%.0f of %.0f "
                            "correspondences inliers, %.2f px RMS)",
                            d.recovery.rotation_change_deg, d.recovery.centre_change_mm,
                            static_cast<double>(d.recovery.inliers),
                            static_cast<double>(d.recovery.correspondences), d.recovery.rms_px));
      else
        event(formatNumbers("frame %.0f: drift of projector ", static_cast<double>(at)) + name +
              "; not recovered: " + d.error);
      res.drifts.push_back(std::move(d));
    }
    return {};
  };

  // Render task, before frame req.frame is made: a rebuilt display after an autocalibration, a
  // newer surface from the model (blend masks again, render in full), the caller's hook.
  auto beforeFrame = [&](const unit::RenderRequest& req) -> std::expected<void, std::string> {
    const std::int64_t frame = req.frame;
    if (rebuild_display) {
      rebuild_display = false;
      auto rebuilt = makeDisplay(**egl, res.calibration, hu.plan(), o, *content);
      if (!rebuilt) return std::unexpected(rebuilt.error());
      display = std::move(*rebuilt);
      source.setDisplay(*display);
      auto sfc = model.surface();
      if (!sfc) return std::unexpected("run: the model lost its surface");
      if (auto r = display->setSurface(sfc->mesh); !r) return std::unexpected("run: " + r.error());
      shown_version = sfc->version;
      ++res.surfaces_shown;
      for (std::size_t i : awaiting_rebuild) res.drifts[i].rebuilt_at = frame - start;
      awaiting_rebuild.clear();
      event(formatNumbers("frame %.0f: display rebuilt with the recovered pose(s), surface v%.0f",
                          static_cast<double>(frame - start), static_cast<double>(shown_version)));
    } else if (auto sfc = model.surface(); sfc && sfc->version != shown_version) {
      if (auto r = display->setSurface(sfc->mesh); !r) return std::unexpected("run: " + r.error());
      shown_version = sfc->version;
      ++res.surfaces_shown;
      source.invalidate();
    }
    if (o.on_frame)
      if (auto g = gazeAt(req.start)) o.on_frame(frame, *display, *g);
    return {};
  };

  unit::RunHooks hooks;
  hooks.on_capture = [&](const unit::MatchedCapture& m) { stream->consume(m); };
  hooks.on_diagnostics = [&](const unit::UnitStats& s) {
    if (stopRequested()) hu.requestStop();
    if (!failure.empty()) return;
    if (o.progress)
      o.progress(formatNumbers(
          "frame %.0f of %.0f, %.0f code sets, %.0f model updates, %.0f drifts",
          static_cast<double>(s.frames), static_cast<double>(start + o.frames),
          static_cast<double>(res.sets_decoded), static_cast<double>(res.model_updates),
          static_cast<double>(res.drifts.size())));
    if (auto r = updateModel(); !r) fail(r.error());
  };
  hooks.on_render = [&](const unit::RenderRequest& req) {
    // After an error nothing more is drawn: the projectors keep their last frame.
    if (!failure.empty()) return;
    made_frame = req.frame;
    auto gl = unit::GlContextScope::enter(**egl);
    if (!gl) return fail("run: EGL on the render task's thread: " + gl.error());
    if (auto r = beforeFrame(req); !r) return fail(r.error());
    if (auto r = source.render(req, handoff); !r)
      fail("run: display: " + r.error() + (gaze_error.empty() ? "" : " (" + gaze_error + ")"));
  };
  // The scanout threads take exactly the frame they present, never waiting (no GL there).
  hooks.frame_source = handoff.frameSource();

  const unit::UnitStats before = hu.stats();
  unit::releaseCurrentGlContext();  // the render task takes it on the worker for each frame
  auto ran = hu.run(o.frames, hooks);
  // The pipeline's GL objects are released on this thread.
  if (auto r = (*egl)->makeCurrent(); !r && ran) ran = std::unexpected("EGL: " + r.error());
  if (!ran) return std::unexpected("run: " + ran.error());
  if (!failure.empty()) return std::unexpected(failure);

  const unit::UnitStats after = hu.stats();
  const auto hc = handoff.counts();
  res.frames = o.frames;
  res.renders = source.counts().renders;
  res.packs = source.counts().packs;
  res.frames_published = hc.published;
  res.frames_taken = hc.taken;
  res.frames_missing = hc.missing;
  res.presents = after.presents - before.presents;
  res.present_repeats = after.present_repeats - before.present_repeats;
  const auto& sc = stream->counters();
  const auto& fc = source.counts();
  std::string md =
      formatNumbers("%.0f frames displayed to the viewer", static_cast<double>(o.frames)) +
      " (tracker: " + tracker.name() + "), eye image " +
      formatNumbers("%.0fx%.0f, looking at (%.0f, ", o.eye_size.width, o.eye_size.height,
                    target[0]) +
      formatNumbers("%.0f, %.0f) mm; content: ", target[1], target[2]) +
      (o.content.empty() ? std::string("the test card on a desktop plane") : o.content.string()) +
      ".\n\n";
  md += formatNumbers(
            "Frames, made by the render task (worker thread) two frames ahead: %.0f full GPU "
            "renders (%.1f s), %.0f packed with their code planes (%.1f s). ",
            static_cast<double>(res.renders), fc.render_s, static_cast<double>(res.packs),
            fc.pack_s) +
        formatNumbers(
            "Hand-off: %.0f frames published, %.0f projector frames taken by the scanout "
            "threads, %.0f asked for and not finished; the unit showed %.0f projector frames and "
            "kept the last one %.0f times (repeats).\n\n",
            static_cast<double>(res.frames_published), static_cast<double>(res.frames_taken),
            static_cast<double>(res.frames_missing), static_cast<double>(res.presents),
            static_cast<double>(res.present_repeats));
  md +=
      formatNumbers("Hidden scanning: %.0f captures decoded, %.0f rejected, %.0f code sets; ",
                    static_cast<double>(sc.accepted), static_cast<double>(sc.rejected),
                    static_cast<double>(sc.completed)) +
      formatNumbers(
          "%.0f model updates recomputed pixels, %.0f surface versions shown; %.0f drifts "
          "reported, ",
          static_cast<double>(res.model_updates), static_cast<double>(res.surfaces_shown),
          static_cast<double>(res.drifts.size() + res.drifted_cameras.size())) +
      formatNumbers("%.0f projectors autocalibrated.\n",
                    static_cast<double>(std::count_if(res.drifts.begin(), res.drifts.end(),
                                                      [](const auto& d) { return d.recovered; })));
  if (!res.events.empty()) {
    md += "\nEvents (frames from the display's start):\n\n";
    for (const auto& l : res.events) md += "- " + l + "\n";
  }
  res.markdown = std::move(md);
  return res;
}

}  // namespace procam::host
