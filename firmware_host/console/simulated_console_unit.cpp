#include "firmware_host/console/simulated_console_unit.hpp"

#include <cmath>

#include "firmware_host/console/test_patterns.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/office_world.hpp"
#include "sched/frame_grid.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"

namespace procam::console {

cv::Mat thermometerWords(const cv::Mat& grey, int planes) {
  CV_Assert(grey.type() == CV_8UC1 && planes >= 1 && planes <= 31);
  cv::Mat words(grey.size(), CV_32SC1);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const int lit = (grey.at<std::uint8_t>(y, x) * planes + 127) / 255;
      words.at<std::int32_t>(y, x) = static_cast<std::int32_t>((1u << lit) - 1u);
    }
  return words;
}

std::expected<std::unique_ptr<SimulatedConsoleUnit>, std::string> SimulatedConsoleUnit::create(
    SimUnitOptions options) {
  std::unique_ptr<SimulatedConsoleUnit> u(new SimulatedConsoleUnit());
  u->options_ = options;
  auto unit = hw::loadUnitFile(options.unit_file);
  if (!unit) return std::unexpected(unit.error());
  u->unit_ = std::move(*unit);
  auto plan = sched::buildPlan(u->unit_.plan, u->unit_.timing);
  if (!plan) return std::unexpected(options.unit_file + ": plan: " + plan.error());
  if (const auto v = sched::validatePlan(*plan, u->unit_.timing); !v.empty())
    return std::unexpected(options.unit_file + ": the plan breaks " + std::to_string(v.size()) +
                           " timing rule(s), the first: " + v.front().describe());
  u->plan_ = *plan;

  auto inst = hw::sim::loadInstallationFile(options.installation_file);
  if (!inst) return std::unexpected(inst.error());
  // Same devices by name, size and rate; the installation may name the unit it was written for
  // (default.yaml is office1998.yaml's simulated twin), so the unit name is not compared.
  inst->unit.clear();
  if (auto same = hw::sim::checkAgainstUnit(*inst, u->unit_); !same)
    return std::unexpected(options.installation_file + " against " + options.unit_file + ": " +
                           same.error());
  auto world = hw::sim::OfficeWorld::create(std::move(*inst));
  if (!world) return std::unexpected(options.installation_file + ": " + world.error());
  u->world_ = std::move(*world);
  u->light_ = std::make_unique<hw::sim::LightTransport>(*u->world_);
  u->projectors_.resize(u->unit_.projectors.size());

  sched::ExecutiveConfig cfg;
  cfg.unit = u->unit_.timing;
  cfg.plan = u->plan_;
  cfg.lock = u->unit_.lock;
  cfg.realtime = u->unit_.realtime;
  u->exec_ = std::make_unique<sched::Executive>(u->clock_, std::move(cfg), nullptr);
  SimulatedConsoleUnit* self = u.get();
  if (auto b = u->exec_->bind("render", [self](const auto& ctx) { self->render(ctx); }); !b)
    return std::unexpected(options.unit_file + ": tasks: " + b.error());
  if (auto b = u->exec_->bind("diagnostics", [self](const auto& ctx) { self->diagnostics(ctx); });
      !b)
    return std::unexpected(options.unit_file + ": tasks: " + b.error());
  return u;
}

SimulatedConsoleUnit::~SimulatedConsoleUnit() {
  stop();
}

void SimulatedConsoleUnit::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { exec_->run(-1); });
}

void SimulatedConsoleUnit::stop() {
  if (!thread_.joinable()) return;
  exec_->requestStop();
  thread_.join();
}

void SimulatedConsoleUnit::render(const sched::TaskContext& ctx) {
  // The simulated clock does not move while this thread works, so wall-clock pacing here slows
  // the simulation without touching any simulated timing figure.
  if (options_.pace.count() > 0) std::this_thread::sleep_for(options_.pace);
  struct Show {
    int projector;
    cv::Mat words;
    bool pattern;
  };
  std::vector<Show> shows;
  {
    std::lock_guard lock(mu_);
    for (std::size_t p = 0; p < projectors_.size(); ++p) {
      auto& s = projectors_[p];
      if (!s.dirty && !repaint_) continue;
      s.dirty = false;
      const cv::Mat& words =
          paused_ || s.pattern.empty()
              ? cv::Mat(light_->frames(static_cast<int>(p)).size(), CV_32SC1, cv::Scalar(0))
              : s.pattern;
      shows.push_back({static_cast<int>(p), words.clone(), !paused_ && !s.pattern.empty()});
    }
    repaint_ = false;
  }
  {
    std::lock_guard lock(light_mu_);
    for (const auto& s : shows) (void)light_->show(s.projector, ctx.frame + 1, s.words);
  }
  // Only once the projector has the frame: a reader told "shown from" finds it there.
  std::lock_guard lock(mu_);
  for (const auto& s : shows)
    if (s.pattern) projectors_[static_cast<std::size_t>(s.projector)].shown_from = ctx.frame + 1;
}

void SimulatedConsoleUnit::diagnostics(const sched::TaskContext& ctx) {
  feed_.update(exec_->stats(), ctx.clock.now());
  // What each camera sees in this frame, at its first trigger of the frame (slot 0 otherwise).
  const auto& fp = plan_.frame(ctx.frame);
  for (int c = 0; c < static_cast<int>(unit_.cameras.size()); ++c) {
    int slot = 0;
    sched::Nanos offset(60'000),
        exposure = unit_.timing.cameras[static_cast<std::size_t>(c)].exposure;
    for (const auto& t : fp.triggers)
      if (t.camera == c) {
        slot = t.slot;
        offset = t.offset;
        exposure = t.exposure;
        break;
      }
    std::expected<cv::Mat, std::string> img;
    {
      std::lock_guard lock(light_mu_);
      const hw::sim::Exposure e{c, world_->clock().slotStart(ctx.frame, slot) + offset, exposure};
      img = light_->capture(e);
    }
    if (img) (void)pictures_.publish(ImageKind::Capture, c, *img);
  }
}

cv::Mat SimulatedConsoleUnit::displayedWords(int projector, std::int64_t frame) {
  std::lock_guard lock(light_mu_);
  return light_->frames(projector).wordsFor(frame).clone();
}

std::optional<std::int64_t> SimulatedConsoleUnit::patternShownFrom(int projector) const {
  std::lock_guard lock(mu_);
  return projectors_[static_cast<std::size_t>(projector)].shown_from;
}

ConsoleStatus SimulatedConsoleUnit::status() {
  ConsoleStatus s;
  const sched::ExecutiveStats st = feed_.latest();
  s.unit = unit_.name;
  {
    std::lock_guard lock(mu_);
    int patterns = 0;
    for (const auto& p : projectors_) patterns += p.pattern.empty() ? 0 : 1;
    s.mode = paused_    ? "paused"
             : patterns ? "test pattern on " + std::to_string(patterns) + " projector(s)"
                        : std::string(sched::planKindName(plan_.kind));
  }
  s.uptime_s = feed_.uptimeS();
  s.frames = st.frames;
  s.lock_state = st.lock_state;
  s.lock_phase_error_us = sched::toMicros(st.lock_phase_error);
  s.lock_period_us = st.lock_period_ns / 1000.0;
  for (const auto& p : unit_.projectors) {
    s.projectors.push_back(p.name);
    s.backends.push_back({"projector " + p.name, "sim (office light transport)"});
  }
  for (const auto& c : unit_.cameras) {
    s.cameras.push_back(c.name);
    s.backends.push_back({"camera " + c.name, c.backend + " (office light transport)"});
  }
  s.backends.push_back({"clock", "simulated (lockstep)"});
  for (const auto& t : st.tasks)
    if (t.overruns > 0)
      s.errors.push_back("task " + t.name + " overran its budget " + std::to_string(t.overruns) +
                         " time(s)");
  if (st.frames_skipped > 0)
    s.errors.push_back(std::to_string(st.frames_skipped) +
                       " frame(s) skipped: the real-time thread woke too late");
  if (st.ring_dropped > 0)
    s.errors.push_back(std::to_string(st.ring_dropped) + " statistics sample(s) dropped");
  return s;
}

std::expected<void, std::string> SimulatedConsoleUnit::action(const ActionRequest& r) {
  std::lock_guard lock(mu_);
  if (r.name == "pause" || r.name == "resume") {
    paused_ = r.name == "pause";
    repaint_ = true;
    return {};
  }
  if (r.name == "test_pattern") {
    if (paused_) return std::unexpected("the display is paused: resume it first");
    const int p = std::stoi(r.args.at("projector"));
    auto& s = projectors_.at(static_cast<std::size_t>(p));
    const std::string& name = r.args.at("pattern");
    if (name == "none") {
      s.pattern = cv::Mat();
    } else {
      const auto& d = unit_.projectors[static_cast<std::size_t>(p)];
      auto grey = makeTestPattern(name, {d.width, d.height}, p);
      if (!grey) return std::unexpected(grey.error());
      s.pattern = thermometerWords(*grey, plan_.slots_per_frame);
    }
    s.dirty = true;
    s.shown_from.reset();
    return {};
  }
  // scan, calibrate: the scan and calibration pipelines are not joined to procamd yet.
  return std::unexpected("'" + r.name +
                         "' is not available in this build: procamd does not run the scan and "
                         "calibration pipelines yet (issue 8)");
}

}  // namespace procam::console
