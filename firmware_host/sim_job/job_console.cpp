#include "firmware_host/sim_job/job_console.hpp"

#include "firmware_host/console/model_pictures.hpp"
#include "firmware_host/console/unit_status.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "render/renderer.hpp"
#include "sched/plan_builder.hpp"

namespace procam::console {

JobConsole::JobConsole(hw::UnitDescription unit, sched::SlotPlan plan, JobConsoleOptions options)
    : unit_(std::move(unit)), plan_(std::move(plan)), options_(options) {}

std::expected<std::unique_ptr<JobConsole>, std::string> JobConsole::create(
    hw::UnitDescription unit, JobConsoleOptions options) {
  if (options.picture_every < 1)
    return std::unexpected("console: picture_every " + std::to_string(options.picture_every) +
                           ": expected at least 1");
  if (options.model_every < 1)
    return std::unexpected("console: model_every " + std::to_string(options.model_every) +
                           ": expected at least 1");
  // The plan the job's SimUnit runs, built the same way (sim_unit.cpp), so /api/plan answers
  // before the display stage starts.
  auto plan = sched::buildPlan(unit.plan, unit.timing);
  if (!plan) return std::unexpected(unit.source_file + ": plan: " + plan.error());
  std::unique_ptr<JobConsole> c(new JobConsole(std::move(unit), std::move(*plan), options));
  c->last_capture_picture_.assign(c->unit_.cameras.size(), -1'000'000);
  for (const auto& p : c->unit_.projectors) c->has_controller_.push_back(p.controller == "dlpc350");
  return c;
}

void JobConsole::addError(std::string text) {
  std::lock_guard lock(mu_);
  errors_.push_back(std::move(text));
  if (errors_.size() > 20) errors_.erase(errors_.begin());
}

void JobConsole::publish(ImageKind kind, int index, const cv::Mat& image) {
  if (image.empty()) return;
  if (auto p = pictures_.publish(kind, index, image); !p) addError(p.error());
}

unit::RunHooks JobConsole::wrap(unit::SimUnit& unit, unit::RunHooks job,
                                JobDisplayProducts products) {
  {
    std::lock_guard lock(mu_);
    running_ = true;
    run_frames_ = products.frames;
    run_started_ = unit.nextFrame();
    has_controller_.clear();
    for (int j = 0; j < static_cast<int>(unit_.projectors.size()); ++j)
      has_controller_.push_back(unit.hasController(j));
  }
  frame_decided_ = -1;
  held_from_ = held_below_ = 0;
  // The scan stage's model and the display's first blend masks, before the first frame: this is
  // the display stage's thread, where its EGL context is current.
  model_version_ = blend_version_ = 0;
  blend_display_ = nullptr;
  last_model_pictures_ = last_view_ = -1'000'000;
  if (const unit::DisplayPipeline* display = products.display ? products.display() : nullptr)
    publishBlend(*display, products);
  if (products.model != nullptr) {
    if (auto sfc = products.model->surface()) model_version_ = sfc->version;
    const auto maps = modelMaps(*products.model);
    if (auto p = publishModelPictures(pictures_, unit_, maps, *products.model); !p)
      addError("model pictures: " + p.error());
  }

  unit::RunHooks h;
  auto shared = std::make_shared<unit::RunHooks>(std::move(job));
  h.on_capture = [this, shared](const unit::MatchedCapture& m) {
    const auto cam = static_cast<std::size_t>(m.camera);
    if (!m.image.empty() && m.frame - last_capture_picture_[cam] >= options_.picture_every) {
      last_capture_picture_[cam] = m.frame;
      publish(ImageKind::Capture, m.camera, m.image);
    }
    // A held frame showed the previous frame's code planes: decoding it would corrupt a set.
    if (m.frame >= held_from_ && m.frame < held_below_) {
      ++withheld_;
      return;
    }
    if (shared->on_capture) shared->on_capture(m);
  };
  h.on_diagnostics = [this, shared, &unit, products](const unit::UnitStats& s) {
    if (shared->on_diagnostics) shared->on_diagnostics(s);
    onDiagnostics(unit, s, products);
  };
  h.frame_source = [this, shared, products](const unit::FrameRequest& r) -> cv::Mat {
    const bool first = r.frame != frame_decided_;
    if (first) {
      // Decided once a frame, so that every projector holds (or shows) the same frame.
      frame_decided_ = r.frame;
      frame_held_ = paused_.load();
      if (frame_held_) {
        if (held_below_ < r.frame) held_from_ = r.frame;  // a new pause
        held_below_ = r.frame + 1;
      }
    }
    if (frame_held_) {
      ++held_;
      return {};  // the projector holds its last frame (SimUnit counts the repeat)
    }
    cv::Mat words = shared->frame_source ? shared->frame_source(r) : cv::Mat();
    if (first) afterFrame(r, products);
    return words;
  };
  // The job's own tasks, as they are (the console looks at captures and frames only).
  h.on_render = shared->on_render;
  h.on_decode = shared->on_decode;
  return h;
}

void JobConsole::afterFrame(const unit::FrameRequest& r, const JobDisplayProducts& products) {
  const unit::DisplayPipeline* display = products.display ? products.display() : nullptr;
  if (display == nullptr) return;
  if (r.frame - last_view_ >= options_.picture_every) {
    last_view_ = r.frame;
    // Pass 1 of the last full render: what the tracked eye should see.
    publish(ImageKind::View, 0, display->renderer().desiredImage());
  }
  publishBlend(*display, products);
}

void JobConsole::publishBlend(const unit::DisplayPipeline& display,
                              const JobDisplayProducts& products) {
  // The masks the display multiplies by, for the surface it has now (the stage sets the model's
  // latest surface on it at a frame's start, and rebuilds the pipeline after autocalibration).
  std::uint64_t version = 0;
  if (products.model != nullptr)
    if (auto sfc = products.model->surface()) version = sfc->version;
  if (version == blend_version_ && &display == blend_display_) return;
  blend_version_ = version;
  blend_display_ = &display;
  for (int j = 0; j < display.projectorCount(); ++j) {
    const int ri = display.rendererIndex(j);
    if (ri >= 0) publish(ImageKind::Blend, j, display.renderer().blendMask16(ri));
  }
}

void JobConsole::onDiagnostics(unit::SimUnit& unit, const unit::UnitStats& s,
                               const JobDisplayProducts& products) {
  const auto live = unit.runStats();
  if (live) feed_.update(*live, unit.clock().now(), s.usb_errors);
  std::uint64_t version = 0;
  if (products.model != nullptr)
    if (auto sfc = products.model->surface()) version = sfc->version;
  {
    std::lock_guard lock(mu_);
    usb_errors_ = s.usb_errors;
    reprograms_ = s.controller_reprograms;
    surface_version_ = version;
  }
  // The job's hook just updated the model on this thread; nothing else touches it meanwhile.
  const std::int64_t frame = live ? live->frames : 0;
  if (products.model == nullptr || version == model_version_ ||
      frame - last_model_pictures_ < options_.model_every)
    return;
  model_version_ = version;
  last_model_pictures_ = frame;
  const auto maps = modelMaps(*products.model);
  if (auto p = publishModelPictures(pictures_, unit_, maps, *products.model); !p)
    addError("model pictures: " + p.error());
}

void JobConsole::finish(std::string how) {
  std::lock_guard lock(mu_);
  running_ = false;
  finished_ = true;
  finished_how_ = std::move(how);
  paused_ = false;
}

ConsoleStatus JobConsole::status() {
  ConsoleStatus s;
  s.unit = unit_.name;
  s.viewer = true;
  const sched::ExecutiveStats st = feed_.latest();
  std::vector<bool> controllers;
  {
    std::lock_guard lock(mu_);
    if (finished_) {
      s.mode = "finished";
      s.progress = "the job has ended: " + finished_how_;
    } else if (!running_) {
      s.mode = "starting";
      s.progress = "the job calibrates and scans before it displays; the figures start then";
    } else {
      s.mode = paused_ ? "paused" : std::string(sched::planKindName(plan_.kind));
      s.progress = "job display: frame " + std::to_string(st.frames) + " of " +
                   std::to_string(run_frames_) + ", surface model version " +
                   std::to_string(surface_version_);
    }
    s.errors = errors_;
    if (auto usb = usbErrorsLine(usb_errors_, reprograms_); !usb.empty())
      s.errors.push_back(std::move(usb));
    controllers = has_controller_;
  }
  s.uptime_s = feed_.uptimeS();
  addSimulatedDevices(s, unit_,
                      [&](int j) -> bool { return controllers[static_cast<std::size_t>(j)]; });
  addExecutiveFigures(s, st);
  return s;
}

std::expected<void, std::string> JobConsole::action(const ActionRequest& r) {
  std::lock_guard lock(mu_);
  if (finished_) return std::unexpected("the job has ended");
  if (r.name == "pause" || r.name == "resume") {
    if (!running_)
      return std::unexpected(
          "the job is not displaying yet: its calibrate and scan stages come first");
    // Honoured from the next frame: every projector holds its frame, the job's events wait.
    paused_ = r.name == "pause";
    return {};
  }
  if (r.name == "test_pattern")
    return std::unexpected(
        "the running job's display draws every projector's frame: test patterns need procamd "
        "--mode console");
  if (r.name == "scan")
    return std::unexpected(
        "the running job scans hidden in every frame and updates its model as it goes: a scan "
        "of its own needs procamd --mode console");
  if (r.name == "calibrate")
    return std::unexpected(
        "the running job cannot lend the unit to a calibration: run procamd --mode calibrate "
        "(or --mode console)");
  return std::unexpected("unknown action '" + r.name + "'");
}

}  // namespace procam::console
