#include "firmware_host/sim_job/sim_unit_console.hpp"

#include <algorithm>

#include "firmware_host/console/model_pictures.hpp"
#include "firmware_host/console/unit_status.hpp"
#include "firmware_host/display/display_packing.hpp"
#include "firmware_host/sim_job/job_stages.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "render/egl_context.hpp"
#include "render/renderer.hpp"

namespace procam::console {
namespace {

// The calibration's captures through the unit, refused once the console is stopping, so that
// stop() does not wait for a whole calibration.
class StoppableCapture final : public unit::PlaneCapture {
 public:
  StoppableCapture(unit::PlaneCapture& inner, const std::atomic<bool>& stop)
      : inner_(inner), stop_(stop) {}
  std::expected<std::vector<std::vector<cv::Mat>>, std::string> capturePlanes(
      int projector, std::span<const cv::Mat> planes) override {
    if (stop_) return std::unexpected("the console was stopped");
    return inner_.capturePlanes(projector, planes);
  }
  int cameraCount() const override { return inner_.cameraCount(); }

 private:
  unit::PlaneCapture& inner_;
  const std::atomic<bool>& stop_;
};

// Code words (bit p = pattern p) of a projector's code set, for packing test patterns.
cv::Mat codeWords(const unit::UnitCodeSet& codes, cv::Size size) {
  cv::Mat words(size, CV_32SC1, cv::Scalar(0));
  for (std::size_t p = 0; p < codes.patterns.size(); ++p) {
    cv::Mat bit;
    cv::compare(codes.patterns[p], 0, bit, cv::CMP_NE);
    for (int y = 0; y < size.height; ++y) {
      const std::uint8_t* b = bit.ptr<std::uint8_t>(y);
      std::int32_t* w = words.ptr<std::int32_t>(y);
      for (int x = 0; x < size.width; ++x)
        if (b[x]) w[x] |= static_cast<std::int32_t>(1u << p);
    }
  }
  return words;
}

}  // namespace

sched::ExecutiveStats combineRuns(const sched::ExecutiveStats& a, const sched::ExecutiveStats& b) {
  sched::ExecutiveStats s = b;
  s.frames += a.frames;
  s.frames_skipped += a.frames_skipped;
  s.triggers += a.triggers;
  s.invalidated += a.invalidated;
  s.invalid_late += a.invalid_late;
  s.invalid_skipped += a.invalid_skipped;
  s.ring_dropped += a.ring_dropped;
  s.wake.merge(a.wake);
  // Both runs have the unit's task table, in its order.
  for (std::size_t i = 0; i < s.tasks.size() && i < a.tasks.size(); ++i)
    s.tasks[i].merge(a.tasks[i]);
  if (s.tasks.empty()) s.tasks = a.tasks;
  return s;
}

SimUnitConsole::SimUnitConsole(unit::SimUnit& unit, SimUnitConsoleOptions options)
    : unit_(unit), options_(std::move(options)) {}

std::expected<std::unique_ptr<SimUnitConsole>, std::string> SimUnitConsole::create(
    unit::SimUnit& unit, SimUnitConsoleOptions options) {
  if (options.run_frames < 1)
    return std::unexpected("console: run_frames " + std::to_string(options.run_frames) +
                           ": expected at least 1");
  if (options.picture_every < 1)
    return std::unexpected("console: picture_every " + std::to_string(options.picture_every) +
                           ": expected at least 1");
  const auto& desc = unit.unit();
  if (options.calibration && (options.calibration->cameras.size() != desc.cameras.size() ||
                              options.calibration->projectors.size() != desc.projectors.size()))
    return std::unexpected(
        "console: the calibration has " + std::to_string(options.calibration->cameras.size()) +
        " camera(s) and " + std::to_string(options.calibration->projectors.size()) +
        " projector(s): expected the unit's " + std::to_string(desc.cameras.size()) + " and " +
        std::to_string(desc.projectors.size()));
  std::unique_ptr<SimUnitConsole> c(new SimUnitConsole(unit, std::move(options)));
  c->projectors_.resize(desc.projectors.size());
  c->last_picture_.assign(desc.cameras.size(), -1'000'000);
  c->calibration_ = c->options_.calibration;
  for (std::size_t j = 0; j < desc.projectors.size(); ++j)
    c->codes_.push_back(codeWords(unit.composer().codes(static_cast<int>(j)),
                                  {desc.projectors[j].width, desc.projectors[j].height}));
  SimUnitConsole* self = c.get();
  c->hooks_.frame_source = [self](const unit::FrameRequest& r) { return self->frameFor(r); };
  c->hooks_.on_capture = [self](const unit::MatchedCapture& m) { self->onCapture(m); };
  c->hooks_.on_diagnostics = [self](const unit::UnitStats& s) { self->onDiagnostics(s); };
  return c;
}

SimUnitConsole::~SimUnitConsole() {
  stop();
}

void SimUnitConsole::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { loop(); });
}

void SimUnitConsole::stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  unit_.requestStop();
  thread_.join();
}

void SimUnitConsole::setProgress(std::string text) {
  std::lock_guard lock(mu_);
  progress_ = std::move(text);
}

void SimUnitConsole::addError(std::string text) {
  std::lock_guard lock(mu_);
  errors_.push_back(std::move(text));
  if (errors_.size() > 20) errors_.erase(errors_.begin());
}

void SimUnitConsole::loop() {
  while (!stop_) {
    bool calibrate_now = false, finish_scan = false;
    {
      std::lock_guard lock(mu_);
      calibrate_now = calibrate_asked_;
      finish_scan = scan_ready_;
    }
    if (finish_scan) {
      auto r = finishScan();
      std::lock_guard lock(mu_);
      scanning_ = scan_ready_ = false;
      if (!r) {
        errors_.push_back("scan: " + r.error());
        progress_ = "scan failed: " + r.error();
      }
      continue;
    }
    if (calibrate_now) {
      auto r = calibrate();
      std::lock_guard lock(mu_);
      calibrate_asked_ = calibrating_ = false;
      if (!r) {
        errors_.push_back("calibration: " + r.error());
        progress_ = "calibration failed: " + r.error();
      }
      continue;
    }
    auto run = unit_.run(options_.run_frames, hooks_);
    finished_runs_ = combineRuns(finished_runs_, unit_.stats().last_run);
    if (!run) {
      std::lock_guard lock(mu_);
      errors_.push_back("the unit stopped: " + run.error());
      failed_ = true;
      return;
    }
    readBackPatterns();
  }
}

cv::Mat SimUnitConsole::frameFor(const unit::FrameRequest& r) {
  // The simulated clock does not move while this thread works, so wall-clock pacing here slows
  // the simulation without changing any simulated timing figure.
  if (r.projector == 0 && options_.pace.count() > 0) std::this_thread::sleep_for(options_.pace);
  if (r.projector == 0) readBackPatterns();
  cv::Mat drive;
  {
    std::lock_guard lock(mu_);
    if (paused_) {
      ++held_;
      return {};  // the projector holds its last frame
    }
    auto& s = projectors_[static_cast<std::size_t>(r.projector)];
    if (s.pattern) {
      drive = s.drive;
      if (!s.first_frame) {
        s.first_frame = r.frame;
        // The middle of the frame: inside the projector frame SimUnit shows this one in.
        s.shown_at = r.start + sched::framePeriodForRate(frameRateHz()) / 2;
      }
    }
  }
  ++composed_;
  if (!drive.empty()) {
    auto packed = unit::packDriveImage(drive, *r.slots, r.frame,
                                       codes_[static_cast<std::size_t>(r.projector)]);
    if (packed) return unit::rendererFrameWords(*packed);
    addError("test pattern on projector " + std::to_string(r.projector) + ": " + packed.error());
    return {};
  }
  auto m = unit_.composer().compose(r.projector, *r.slots);
  if (!m) {
    addError("display: " + m.error());
    return {};
  }
  return *m;
}

// On the unit's thread (a hook, or between runs): nothing else touches the light transport then.
void SimUnitConsole::readBackPatterns() {
  auto& world = unit_.world();
  const sched::Nanos period = sched::framePeriodForRate(frameRateHz());
  std::lock_guard lock(mu_);
  for (std::size_t j = 0; j < projectors_.size(); ++j) {
    auto& s = projectors_[j];
    if (!s.pattern || !s.first_frame || s.shown) continue;
    // SimUnit hands a frame to the projector one frame ahead; it is there once that frame ran.
    if (unit_.clock().now() < s.shown_at + period) continue;
    const int w = world.projectorIndex(unit_.unit().projectors[j].name);
    auto& frames = unit_.light().frames(w);
    const std::int64_t pf = world.clock().frameAt(s.shown_at);
    ShownPattern shown;
    shown.frame = *s.first_frame;
    shown.words = frames.wordsFor(pf).clone();
    shown.before = frames.wordsFor(pf - 1).clone();
    s.shown = std::move(shown);
  }
}

std::optional<ShownPattern> SimUnitConsole::patternShown(int projector) const {
  std::lock_guard lock(mu_);
  if (projector < 0 || projector >= static_cast<int>(projectors_.size())) return std::nullopt;
  return projectors_[static_cast<std::size_t>(projector)].shown;
}

void SimUnitConsole::onCapture(const unit::MatchedCapture& m) {
  if (!m.image.empty() &&
      m.frame - last_picture_[static_cast<std::size_t>(m.camera)] >= options_.picture_every) {
    last_picture_[static_cast<std::size_t>(m.camera)] = m.frame;
    if (auto p = pictures_.publish(ImageKind::Capture, m.camera, m.image); !p) addError(p.error());
  }
  bool start_scan = false;
  {
    std::lock_guard lock(mu_);
    start_scan = scan_asked_;
    scan_asked_ = false;
    if (!scanning_ || scan_ready_) return;
  }
  if (start_scan) {
    scan_maps_.clear();
    scan_started_ = m.frame;
    auto stream = unit::HiddenScanStream::forUnit(
        unit_, host::scanOptions().decode, [this](const unit::DecodedSet& set) {
          const auto& cal = *calibration_;  // set before scanning_, never changed while it runs
          if (!cal.cameras[static_cast<std::size_t>(set.camera)].calibrated ||
              !cal.projectors[static_cast<std::size_t>(set.projector)].calibrated ||
              set.maps->validFraction() <= 0)
            return;
          scan_maps_[{set.camera, set.projector}] = {set.camera, set.projector,
                                                     set.maps->col.clone(), set.maps->row.clone()};
        });
    if (!stream) {
      std::lock_guard lock(mu_);
      errors_.push_back("scan: " + stream.error());
      scanning_ = false;
      return;
    }
    stream_.emplace(std::move(*stream));
  }
  if (!stream_) return;
  stream_->consume(m);
  const std::int64_t cycle = static_cast<std::int64_t>(unit_.plan().frames.size());
  std::lock_guard lock(mu_);
  scan_pairs_done_ = static_cast<int>(scan_maps_.size());
  progress_ = "scanning: " + std::to_string(scan_pairs_done_) + " of " +
              std::to_string(scan_pairs_) + " camera-projector pairs decoded";
  const bool all = scan_pairs_done_ >= scan_pairs_;
  const bool late = m.frame - scan_started_ > options_.scan_cycles * cycle;
  if (all || late) {
    scan_ready_ = true;
    unit_.requestStop();  // the model is built between runs
  }
}

void SimUnitConsole::onDiagnostics(const unit::UnitStats& s) {
  const auto live = unit_.runStats();
  const sched::ExecutiveStats all = live ? combineRuns(finished_runs_, *live) : finished_runs_;
  feed_.update(all, unit_.clock().now(), s.usb_errors);
  // The USB path's state for the status errors: the count rises while a controller is away.
  std::lock_guard lock(mu_);
  usb_errors_ = s.usb_errors;
  reprograms_ = s.controller_reprograms;
}

std::expected<void, std::string> SimUnitConsole::finishScan() {
  stream_.reset();
  std::vector<unit::CodeMaps> maps;
  for (auto& [key, m] : scan_maps_) maps.push_back(m);
  if (maps.empty())
    return std::unexpected("no camera-projector pair completed a code set in " +
                           std::to_string(options_.scan_cycles) + " plan cycles");
  setProgress("scanning: building the surface model from " + std::to_string(maps.size()) +
              " pairs");
  if (!model_) {
    auto model = unit::SurfaceModel::create(*calibration_);
    if (!model) return std::unexpected(model.error());
    if (auto b = model->build(maps); !b) return std::unexpected("model: " + b.error());
    model_.emplace(std::move(*model));
  } else if (auto u = model_->update(maps); !u) {
    return std::unexpected("model update: " + u.error());
  }
  if (auto p = publishModelPictures(pictures_, unit_.unit(), maps, *model_); !p) return p;
  if (options_.blend_masks)
    if (auto surface = model_->surface()) publishBlendMasks(*surface);
  scans_done_ += 1;
  setProgress("scan done: " + std::to_string(maps.size()) + " pairs, model version " +
              std::to_string(model_->surface() ? model_->surface()->version : 0));
  return {};
}

void SimUnitConsole::publishBlendMasks(const unit::PublishedSurface& surface) {
  // The renderer's own masks for this surface: what the display would multiply by.
  const auto& cal = *calibration_;
  if (!renderer_) {
    if (!egl_) {
      auto ctx = render::EglContext::create();
      if (!ctx) return addError("blend masks: EGL: " + ctx.error());
      egl_ = std::move(*ctx);
    }
    std::vector<render::ProjectorSetup> setups;
    for (const auto& p : cal.projectors)
      if (p.calibrated) setups.push_back({p.name, p.model, p.world_to_device, {}});
    auto r = render::Renderer::create(*egl_, std::move(setups), {});
    if (!r) return addError("blend masks: renderer: " + r.error());
    renderer_ = std::move(*r);
  }
  if (auto s = renderer_->setSurface(surface.mesh); !s)
    return addError("blend masks: " + s.error());
  int ri = 0;
  for (int j = 0; j < static_cast<int>(cal.projectors.size()); ++j) {
    if (!cal.projectors[static_cast<std::size_t>(j)].calibrated) continue;
    if (auto p = pictures_.publish(ImageKind::Blend, j, renderer_->blendMask16(ri)); !p)
      addError(p.error());
    ++ri;
  }
}

std::expected<void, std::string> SimUnitConsole::calibrate() {
  auto& world = unit_.world();
  const unit::SimChessboard& board = *options_.board;
  // Stopping ends the capture in progress after its frame, not after its retries.
  unit::RigPlaneCapture rig(unit_, {.stop = [this] { return stop_.load(); }});
  StoppableCapture capture(rig, stop_);
  setProgress("calibrating: planning board poses");
  const auto poses = unit::planBoardPoses(world, board);
  const unit::BoardSession session = unit::simBoardSession(world, board, poses);
  unit::UnitCalibrationOptions opt;
  opt.camera0_world_to_device = unit::surveyedCamera0(world);
  opt.progress = [this](const std::string& line) { setProgress("calibrating: " + line); };
  auto result = unit::calibrateUnit(capture, unit_.unit(), session, opt);
  // The technician takes the board away again, whatever happened.
  if (auto r = world.moveObject(board.object, unit::parkedBoardPose(world.installation())); !r)
    return std::unexpected(r.error());
  if (!result) return std::unexpected(result.error());
  std::vector<ResidualView> views;
  for (const auto* list : {&result->calibration.cameras, &result->calibration.projectors})
    for (const auto& d : *list)
      if (d.calibrated) views.push_back({d.name, d.rms_px, 0, 0});
  for (auto& v : views)
    for (const auto* reps : {&result->cameras, &result->projectors})
      for (const auto& rep : *reps)
        if (rep.name == v.view) {
          v.points = rep.views;
          v.view += " (" + std::to_string(rep.views) + " board poses)";
        }
  pictures_.setResiduals(std::move(views));
  {
    std::lock_guard lock(mu_);
    calibration_ = result->calibration;
    progress_ = "calibration done: " + std::to_string(result->captures) + " planes shown";
  }
  model_.reset();  // the model and blend masks were of the old calibration
  renderer_.reset();
  calibrations_done_ += 1;
  return {};
}

ConsoleStatus SimUnitConsole::status() {
  ConsoleStatus s;
  const sched::ExecutiveStats st = feed_.latest();
  const auto& desc = unit_.unit();
  s.unit = desc.name;
  {
    std::lock_guard lock(mu_);
    int patterns = 0;
    for (const auto& p : projectors_) patterns += p.pattern ? 1 : 0;
    s.mode = calibrating_ ? "calibrating"
             : scanning_  ? "scanning"
             : paused_    ? "paused"
             : patterns   ? "test pattern on " + std::to_string(patterns) + " projector(s)"
                          : std::string(sched::planKindName(unit_.plan().kind));
    s.progress = progress_;
    s.errors = errors_;
    if (auto usb = usbErrorsLine(usb_errors_, reprograms_); !usb.empty())
      s.errors.push_back(std::move(usb));
  }
  s.uptime_s = feed_.uptimeS();
  addSimulatedDevices(s, desc, [this](int j) { return unit_.hasController(j); });
  addExecutiveFigures(s, st);
  return s;
}

std::expected<void, std::string> SimUnitConsole::action(const ActionRequest& r) {
  std::lock_guard lock(mu_);
  if (failed_) return std::unexpected("the unit has stopped: " + errors_.back());
  if (calibrating_) return std::unexpected("the unit is calibrating: wait for it to finish");
  if (r.name == "pause") {
    if (scanning_) return std::unexpected("a scan is running: wait for it to finish");
    paused_ = true;
    return {};
  }
  if (r.name == "resume") {
    paused_ = false;
    return {};
  }
  if (r.name == "test_pattern") {
    if (paused_) return std::unexpected("the display is paused: resume it first");
    const int p = std::stoi(r.args.at("projector"));
    auto& s = projectors_.at(static_cast<std::size_t>(p));
    const std::string& name = r.args.at("pattern");
    s = ProjectorState{};
    if (name != "none") {
      auto pattern = unit::parseTestPattern(name);
      if (!pattern) return std::unexpected(pattern.error());
      const auto& d = unit_.unit().projectors[static_cast<std::size_t>(p)];
      s.pattern = *pattern;
      s.drive = unit::makeTestPattern(*pattern, {d.width, d.height}, p);
    }
    return {};
  }
  if (r.name == "scan") {
    if (scanning_) return std::unexpected("a scan is already running");
    if (paused_) return std::unexpected("the display is paused: resume it first");
    if (!calibration_)
      return std::unexpected(
          "the unit has no calibration: calibrate it first (or start procamd with --calib FILE)");
    int pairs = 0;
    for (const auto& c : calibration_->cameras)
      for (const auto& p : calibration_->projectors) pairs += c.calibrated && p.calibrated;
    if (pairs == 0)
      return std::unexpected("the calibration has no calibrated camera-projector pair");
    scan_pairs_ = pairs;
    scan_pairs_done_ = 0;
    scanning_ = scan_asked_ = true;
    scan_ready_ = false;
    progress_ = "scanning: waiting for the first capture";
    return {};
  }
  if (r.name == "calibrate") {
    if (scanning_) return std::unexpected("a scan is running: wait for it to finish");
    if (!options_.board)
      return std::unexpected("this unit's installation has no calibration board to hold up");
    calibrate_asked_ = calibrating_ = true;
    progress_ = "calibrating: waiting for the display run to end";
    unit_.requestStop();
    return {};
  }
  return std::unexpected("unknown action '" + r.name + "'");
}

}  // namespace procam::console
