#pragma once
// The console's backend over the job's simulated unit (unit::SimUnit: executive, drivers, light
// transport). A thread of its own runs the unit's plan in long SimUnit::run()s with hooks:
//   frame source  the unit's CPU composer, or a projector's test pattern
//                 (unit/display_test_patterns, packed with the plan's slots so the hidden code
//                 planes go on); while paused it hands out nothing, so every projector holds its
//                 last frame (SimUnit counts the repeats);
//   capture       the cameras' pictures; during a scan the captures of the pattern slots go to
//                 unit::HiddenScanStream (decode), whose sets become the surface model;
//   diagnostics   ExecutiveConsoleFeed from the running executive's lock-free statistics, and
//                 the USB error count of the real DLPC350 driver path (UnitStats).
// The HTTP threads never touch the unit: they read the feed and the picture store, and actions
// only set requests that the unit's thread (its hooks, or the loop between runs) carries out.
// The scan finishes and the calibration runs on the loop thread between runs (SimUnit::
// requestStop ends the run in progress), the calibration through the real capture path
// (unit::RigPlaneCapture) with the simulated technician's board (unit::simBoardSession).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/console/console_backend.hpp"
#include "firmware_host/console/fed_backend.hpp"
#include "firmware_host/display/display_test_patterns.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/surface_model/surface_model.hpp"

namespace procam::render {
class EglContext;
class Renderer;
}  // namespace procam::render

namespace procam::console {

struct SimUnitConsoleOptions {
  // Least wall time a frame takes (16667 us: a unit that looks live in a browser; 0: as fast
  // as the simulation goes). Slept in the frame source, so no simulated figure changes.
  std::chrono::microseconds pace{0};
  // Frames of one SimUnit::run (each run starts a new executive; the frame lock relocks).
  std::int64_t run_frames = 3600;
  // Frames between the camera pictures published (PNG encoding costs a few ms).
  int picture_every = 30;
  // Scan needs a calibration; calibrate makes one. (procamd: --calib FILE.)
  std::optional<unit::UnitCalibration> calibration;
  // The board the simulated technician holds, added to the unit's installation
  // (unit::addSimChessboard); without it calibrate is refused.
  std::optional<unit::SimChessboard> board;
  // Blend masks through the renderer after each scan (needs EGL; llvmpipe is enough).
  bool blend_masks = true;
  // A scan gives up on pairs that have not completed a code set after this many plan cycles.
  int scan_cycles = 4;
};

// A test pattern's trip into the simulated projector: what the office's light transport shows.
struct ShownPattern {
  std::int64_t frame = 0;  // the first unit frame the projector showed it in
  cv::Mat words;           // CV_32SC1, bit k = slot k: the projector's frame then
  cv::Mat before;          // the projector's frame one frame earlier (empty: dark)
};

class SimUnitConsole final : public FedConsoleBackend {
 public:
  // `unit` must outlive the console; nothing else may run it while the console does.
  static std::expected<std::unique_ptr<SimUnitConsole>, std::string> create(
      unit::SimUnit& unit, SimUnitConsoleOptions options = {});
  ~SimUnitConsole() override;
  SimUnitConsole(const SimUnitConsole&) = delete;
  SimUnitConsole& operator=(const SimUnitConsole&) = delete;

  void start();  // runs the unit until stop()
  void stop();

  // The last test pattern of `projector` as the simulated projector showed it (nullopt: none
  // shown since it was asked for).
  std::optional<ShownPattern> patternShown(int projector) const;
  // Frames the projectors held while the display was paused (all projectors together).
  std::uint64_t heldFrames() const { return held_.load(); }
  // Frames composed (the display running), all projectors together.
  std::uint64_t composedFrames() const { return composed_.load(); }
  // Completed scans and calibrations.
  int scansDone() const { return scans_done_.load(); }
  int calibrationsDone() const { return calibrations_done_.load(); }
  const hw::UnitDescription& unit() const { return unit_.unit(); }

  ConsoleStatus status() override;
  sched::SlotPlan plan() override { return unit_.plan(); }
  double frameRateHz() override { return unit_.unit().timing.frame_rate_hz; }
  std::expected<void, std::string> action(const ActionRequest& request) override;

 private:
  struct ProjectorState {
    std::optional<unit::TestPattern> pattern;
    cv::Mat drive;  // the pattern's drive image (CV_8UC3), made when asked for
    std::optional<std::int64_t> first_frame;
    sched::TimePoint shown_at{};  // inside the projector frame that showed it first
    std::optional<ShownPattern> shown;
  };

  SimUnitConsole(unit::SimUnit& unit, SimUnitConsoleOptions options);
  void loop();
  cv::Mat frameFor(const unit::FrameRequest& request);
  void onCapture(const unit::MatchedCapture& capture);
  void onDiagnostics(const unit::UnitStats& stats);
  void readBackPatterns();  // on the unit's thread: the light transport's frames
  std::expected<void, std::string> finishScan();
  std::expected<void, std::string> calibrate();
  void publishBlendMasks(const unit::PublishedSurface& surface);
  void setProgress(std::string text);
  void addError(std::string text);

  unit::SimUnit& unit_;
  SimUnitConsoleOptions options_;
  unit::RunHooks hooks_;
  std::vector<cv::Mat> codes_;           // per projector: code words of the plan's pattern planes
  sched::ExecutiveStats finished_runs_;  // the unit thread's: all completed runs added up
  std::vector<std::int64_t> last_picture_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> held_{0}, composed_{0};
  std::atomic<int> scans_done_{0}, calibrations_done_{0};

  // The unit thread's scan and model state.
  std::optional<unit::HiddenScanStream> stream_;
  std::map<std::pair<int, int>, unit::CodeMaps> scan_maps_;  // (camera, projector)
  std::int64_t scan_started_ = 0;
  std::optional<unit::SurfaceModel> model_;
  std::unique_ptr<render::EglContext> egl_;
  std::unique_ptr<render::Renderer> renderer_;

  mutable std::mutex mu_;  // everything below: shared with the HTTP threads
  std::vector<ProjectorState> projectors_;
  bool paused_ = false;
  bool scan_asked_ = false, scanning_ = false, scan_ready_ = false;
  bool calibrate_asked_ = false, calibrating_ = false;
  int scan_pairs_ = 0, scan_pairs_done_ = 0;
  std::string progress_;
  std::optional<unit::UnitCalibration> calibration_;
  std::vector<std::string> errors_;  // lasting problems (a failed scan, the unit stopped)
  std::uint64_t usb_errors_ = 0, reprograms_ = 0;  // the DLPC350 driver path (UnitStats)
  bool failed_ = false;
};

// Executive statistics of consecutive runs as one: counts and histograms added, the frame lock
// as the later run left it.
sched::ExecutiveStats combineRuns(const sched::ExecutiveStats& earlier,
                                  const sched::ExecutiveStats& later);

}  // namespace procam::console
