#pragma once
// The console's backend over procamd's running job (procamd --simulate --mode run|all --console
// HOST:PORT; docs/console.md). Unlike SimUnitConsole it never drives the unit: the job's display
// stage does (host/job_display.cpp), with hooks of its own, and hands them to wrap() before its
// run. The wrapped hooks call the job's and, on the unit's threads, copy what the console shows:
//   diagnostics   ExecutiveConsoleFeed from the running executive's statistics
//                 (SimUnit::runStats(), lock-free) and the USB error count (UnitStats); when
//                 the surface model has a new version (at most every model_every frames): its
//                 decoded columns, depth per camera and coverage per projector;
//   capture       a camera picture every picture_every frames;
//   frame source  (the job's thread, where its EGL context is current) the viewer's desired
//                 image every picture_every frames, and the display's blend masks whenever the
//                 display's surface or pipeline changed. While paused it hands out nothing, so
//                 every projector holds its last frame, and the captures of held frames are kept
//                 from the job's hidden scanning (they would carry the wrong frame's codes).
// The HTTP threads read only the feed, the picture store and this object's mutex-guarded state;
// nothing they call touches the unit, the model or the display. Actions that need the unit to
// themselves (scan, calibrate) or that the job's display owns (test patterns) answer with the
// reason (409).
#include <atomic>
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "firmware_host/console/console_backend.hpp"
#include "firmware_host/console/fed_backend.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "hw/unit_description.hpp"

namespace procam::unit {
class DisplayPipeline;
class SurfaceModel;
}  // namespace procam::unit

namespace procam::console {

struct JobConsoleOptions {
  int picture_every = 30;  // frames between camera pictures and viewer views (PNG costs ms)
  int model_every = 60;    // least frames between two sets of model pictures
};

// What the display stage lends the console for one run; read only inside the wrapped hooks.
struct JobDisplayProducts {
  // The display pipeline as it is now (the stage rebuilds it after an autocalibration).
  std::function<const unit::DisplayPipeline*()> display;
  const unit::SurfaceModel* model = nullptr;
  std::int64_t frames = 0;  // the run's length, for the progress line
};

class JobConsole final : public FedConsoleBackend {
 public:
  static std::expected<std::unique_ptr<JobConsole>, std::string> create(
      hw::UnitDescription unit, JobConsoleOptions options = {});

  // The display stage's hooks, wrapped; `unit` and the products must outlive the run. Call it
  // once per run, right before SimUnit::run with the returned hooks.
  unit::RunHooks wrap(unit::SimUnit& unit, unit::RunHooks job, JobDisplayProducts products);
  // The job has ended (or was stopped): the status says so until the server stops.
  void finish(std::string how);

  std::uint64_t heldFrames() const { return held_.load(); }
  std::uint64_t withheldCaptures() const { return withheld_.load(); }

  ConsoleStatus status() override;
  sched::SlotPlan plan() override { return plan_; }
  double frameRateHz() override { return unit_.timing.frame_rate_hz; }
  std::expected<void, std::string> action(const ActionRequest& request) override;

 private:
  JobConsole(hw::UnitDescription unit, sched::SlotPlan plan, JobConsoleOptions options);
  void onDiagnostics(unit::SimUnit& unit, const unit::UnitStats& stats,
                     const JobDisplayProducts& products);
  void afterFrame(const unit::FrameRequest& request, const JobDisplayProducts& products);
  void publishBlend(const unit::DisplayPipeline& display, const JobDisplayProducts& products);
  void publish(ImageKind kind, int index, const cv::Mat& image);
  void addError(std::string text);

  const hw::UnitDescription unit_;
  const sched::SlotPlan plan_;
  const JobConsoleOptions options_;
  std::atomic<bool> paused_{false};
  std::atomic<std::uint64_t> held_{0}, withheld_{0};
  // The unit's threads' own (the hooks never run at once on the lockstep clock).
  std::int64_t frame_decided_ = -1;  // the frame whose first request decided frame_held_
  bool frame_held_ = false;
  std::int64_t held_from_ = 0, held_below_ = 0;  // unit frames the projectors held, [from, below)
  std::vector<std::int64_t> last_capture_picture_;
  std::int64_t last_view_ = -1'000'000, last_model_pictures_ = -1'000'000;
  std::uint64_t model_version_ = 0, blend_version_ = 0;
  const unit::DisplayPipeline* blend_display_ = nullptr;

  mutable std::mutex mu_;  // everything below: shared with the HTTP threads
  bool running_ = false, finished_ = false;
  std::string finished_how_;
  std::int64_t run_frames_ = 0, run_started_ = 0;
  std::uint64_t usb_errors_ = 0, reprograms_ = 0, surface_version_ = 0;
  std::vector<bool> has_controller_;
  std::vector<std::string> errors_;
};

}  // namespace procam::console
