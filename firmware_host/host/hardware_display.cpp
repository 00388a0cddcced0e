#include "firmware_host/host/hardware_display.hpp"

#include <EGL/egl.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <deque>
#include <mutex>

#include <opencv2/imgcodecs.hpp>

#include "firmware_host/host/job_stages.hpp"
#include "firmware_host/host/signals.hpp"
#include "firmware_host/host/test_card.hpp"
#include "firmware_host/unit/display_frame_source.hpp"
#include "firmware_host/unit/hidden_scan_stream.hpp"
#include "firmware_host/unit/tracker_fixed.hpp"
#include "firmware_host/unit/tracker_udp.hpp"
#include "render/egl_context.hpp"
#include "render/mesh_io.hpp"

namespace procam::host {
namespace {

std::string fmt(const char* f, double a = 0, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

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

// The GL context for whichever scanout thread asks: current for the call, released after it,
// one thread at a time (EGL allows a context current on one thread only).
class GlTurn {
 public:
  explicit GlTurn(const render::EglContext& egl) : egl_(egl), display_(eglGetCurrentDisplay()) {}
  template <typename F>
  auto operator()(F&& f) {
    std::lock_guard lk(mu_);
    struct Release {
      EGLDisplay d;
      ~Release() { eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }
    };
    ok_ = egl_.makeCurrent();
    Release release{display_};
    return f(ok_);
  }
  void releaseHere() { eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

 private:
  const render::EglContext& egl_;
  EGLDisplay display_;
  std::mutex mu_;
  std::expected<void, std::string> ok_;
};

}  // namespace

std::expected<std::unique_ptr<unit::TrackerSource>, std::string> unitViewerTracker(
    const hw::UnitDescription& unit, const std::string& udp_listen) {
  if (!unit.viewer.tracked) {
    auto f = unit::FixedTracker::fromUnit(unit);
    if (!f) return std::unexpected(unit.source_file + ": viewer: " + f.error());
    return std::make_unique<unit::FixedTracker>(std::move(*f));
  }
  const auto colon = udp_listen.rfind(':');
  unit::UdpTrackerConfig cfg;
  int port = -1;
  if (colon != std::string::npos && colon > 0) {
    const std::string p = udp_listen.substr(colon + 1);
    if (!p.empty() && p.size() <= 5 &&
        std::all_of(p.begin(), p.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; }))
      port = std::stoi(p);
  }
  if (port < 1 || port > 65535)
    return std::unexpected("--tracker '" + udp_listen +
                           "': expected ADDRESS:PORT for the UDP tracker input, e.g. "
                           "0.0.0.0:7800");
  cfg.address = udp_listen.substr(0, colon);
  cfg.port = port;
  auto t = unit::UdpTracker::open(cfg);
  if (!t) return std::unexpected("tracker: " + t.error());
  return std::unique_ptr<unit::TrackerSource>(std::move(*t));
}

std::expected<HardwareDisplayResult, std::string> displayOnUnit(
    unit::HardwareUnit& hu, sched::Clock& clock, const unit::UnitCalibration& calib,
    unit::SurfaceModel& model, unit::TrackerSource& tracker, const HardwareDisplayOptions& o) {
  auto surface = model.surface();
  if (!surface) return std::unexpected("run: the model has no surface: expected a scan first");
  // Content, read and checked before the GPU starts.
  cv::Mat desktop;
  std::optional<render::Mesh> scene;
  const std::string ext = lower(o.content.extension().string());
  if (o.content.empty()) {
    desktop = makeTestCard(o.eye_size);
  } else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    desktop = cv::imread(o.content.string(), cv::IMREAD_COLOR);
    if (desktop.empty())
      return std::unexpected("--content " + o.content.string() +
                             ": not a readable image: expected a PNG or JPEG");
  } else if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") {
    auto m = render::loadMesh(o.content);
    if (!m) return std::unexpected("--content: " + m.error());
    scene = std::move(*m);
  } else {
    return std::unexpected("--content " + o.content.string() + ": extension '" + ext +
                           "': expected .png, .jpg (a desktop image) or .obj, .ply, .gltf, .glb "
                           "(a scene in the world frame, mm)");
  }
  const cv::Vec3d target = o.look_at_mm ? *o.look_at_mm : boxCentre(surface->mesh);

  auto egl = render::EglContext::create();
  if (!egl) return std::unexpected("run: EGL: " + egl.error());
  unit::DisplayOptions dopt;
  dopt.eye_size = o.eye_size;
  if (!desktop.empty()) dopt.shading.lit = false;  // an image carries its own shading
  auto made = unit::DisplayPipeline::create(**egl, calib, hu.plan(), dopt);
  if (!made) return std::unexpected("run: display: " + made.error());
  std::unique_ptr<unit::DisplayPipeline> display = std::move(*made);
  if (auto r = display->setSurface(surface->mesh); !r) return std::unexpected("run: " + r.error());
  if (!desktop.empty()) {
    if (auto r = display->setDesktop(desktop, o.desktop_distance_mm); !r)
      return std::unexpected("run: " + r.error());
  } else if (auto r = display->setScene(*scene); !r) {
    return std::unexpected("run: " + r.error());
  }

  HardwareDisplayResult res;
  res.surfaces_shown = 1;
  std::uint64_t shown_version = surface->version;
  auto* udp = dynamic_cast<unit::UdpTracker*>(&tracker);
  std::string failure;  // first error of the frame source or the model (stops the run)
  std::string gaze_error;
  auto gazeAt = [&](sched::TimePoint t) -> std::optional<unit::Gaze> {
    if (udp) (void)udp->poll(clock.now());
    auto eyes = tracker.eyeAt(t);
    if (!eyes) {
      gaze_error = eyes.error();
      return std::nullopt;
    }
    if (cv::norm(eyes->centre() - target) < 100) {
      gaze_error = fmt("the viewer at (%.0f, %.0f, %.0f) mm is at the point looked at",
                       eyes->centre()[0], eyes->centre()[1], eyes->centre()[2]);
      return std::nullopt;
    }
    return unit::Gaze{eyes->centre(), target};
  };
  unit::FrameSourceOptions fso;
  fso.render_every = std::max<std::int64_t>(1, o.render_every);
  fso.rerender_move_mm = o.rerender_move_mm;
  unit::DisplayFrameSource source(*display, gazeAt, fso);

  // Hidden scanning (worker thread: captures and diagnostics) -> the model.
  std::deque<unit::CodeMaps> pending;
  auto stream =
      unit::HiddenScanStream::forUnit(hu, scanOptions().decode, [&](const unit::DecodedSet& s) {
        ++res.sets_decoded;
        if (!o.model_updates || model.maps(s.camera, s.projector) == nullptr) return;
        pending.push_back({s.camera, s.projector, s.maps->col.clone(), s.maps->row.clone()});
      });
  if (!stream) return std::unexpected("run: " + stream.error());

  GlTurn gl(**egl);
  std::mutex failure_mu;
  auto fail = [&](const std::string& why) {
    std::lock_guard lk(failure_mu);
    if (failure.empty()) failure = why;
    hu.requestStop();
  };
  std::int64_t last_frame = -1;
  unit::RunHooks hooks;
  hooks.on_capture = [&](const unit::MatchedCapture& m) { stream->consume(m); };
  hooks.on_diagnostics = [&](const unit::SimUnitStats& s) {
    if (stopRequested()) hu.requestStop();
    if (o.progress)
      o.progress(fmt("frame %.0f of %.0f, %.0f code sets, %.0f model updates",
                     static_cast<double>(s.frames), static_cast<double>(hu.nextFrame() + o.frames),
                     static_cast<double>(res.sets_decoded),
                     static_cast<double>(res.model_updates)));
    if (pending.empty()) return;
    std::vector<unit::CodeMaps> maps(pending.begin(), pending.end());
    pending.clear();
    auto up = model.update(maps);
    if (!up) return fail("run: model update: " + up.error());
    std::size_t px = 0;
    for (auto n : up->updated_pixels) px += n;
    if (px > 0) ++res.model_updates;
  };
  hooks.frame_source = [&](const unit::FrameRequest& r) -> cv::Mat {
    return gl([&](const std::expected<void, std::string>& current) -> cv::Mat {
      if (!current) {
        fail("run: EGL: " + current.error());
        return {};
      }
      if (r.frame != last_frame) {
        last_frame = r.frame;
        // A newer surface from the model's update: blend masks again, render in full.
        if (auto sfc = model.surface(); sfc && sfc->version != shown_version) {
          if (auto ok = display->setSurface(sfc->mesh); !ok) {
            fail("run: " + ok.error());
            return {};
          }
          shown_version = sfc->version;
          ++res.surfaces_shown;
          source.invalidate();
        }
        if (o.on_frame)
          if (auto g = gazeAt(r.start)) o.on_frame(r.frame, *display, *g);
      }
      cv::Mat words = source(r);
      if (words.empty())
        fail("run: display: " + source.lastError() +
             (gaze_error.empty() ? "" : " (" + gaze_error + ")"));
      return words;
    });
  };
  gl.releaseHere();  // the scanout threads take turns with it from now on
  auto ran = hu.run(o.frames, hooks);
  (void)egl.value()->makeCurrent();  // the pipeline's GL objects go on this thread
  if (!ran) return std::unexpected("run: " + ran.error());
  if (!failure.empty()) return std::unexpected(failure);

  res.frames = o.frames;
  res.renders = source.counts().renders;
  res.packs = source.counts().packs;
  const auto& sc = stream->counters();
  res.markdown =
      fmt("%.0f frames displayed to the viewer", static_cast<double>(o.frames)) +
      " (tracker: " + tracker.name() + "), eye image " +
      fmt("%.0fx%.0f, looking at (%.0f, ", o.eye_size.width, o.eye_size.height, target[0]) +
      fmt("%.0f, %.0f) mm; content: ", target[1], target[2]) +
      (o.content.empty() ? std::string("the test card on a desktop plane") : o.content.string()) +
      ".\n\n" +
      fmt("Frames: %.0f full GPU renders, %.0f packed with their code planes. ",
          static_cast<double>(res.renders), static_cast<double>(res.packs)) +
      fmt("Hidden scanning: %.0f captures decoded, %.0f rejected, %.0f code sets; ",
          static_cast<double>(sc.accepted), static_cast<double>(sc.rejected),
          static_cast<double>(sc.completed)) +
      fmt("%.0f model updates recomputed pixels, %.0f surface versions shown.\n",
          static_cast<double>(res.model_updates), static_cast<double>(res.surfaces_shown));
  return res;
}

}  // namespace procam::host
