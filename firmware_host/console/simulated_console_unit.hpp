#pragma once
// A simulated unit behind the console: the unit's real plan on a real sched::Executive on the
// simulated clock, in a thread of its own, with the simulated office's light transport as its
// projectors and cameras. procamd --simulate can serve the console from it; the console's tests
// run against it. Everything the console reads comes through ExecutiveConsoleFeed and
// PictureStore, filled by worker tasks (diagnostics, render), never by locking the executive.
//
// Test patterns take a projector's whole frame (all planes, the grey level as the number of lit
// planes, a thermometer code), from the frame after the action on. Until the renderer is joined
// up (issue 8) a projector without a test pattern shows nothing (dark).
#include <atomic>
#include <chrono>
#include <expected>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/console/console_backend.hpp"
#include "firmware_host/console/executive_feed.hpp"
#include "firmware_host/console/picture_store.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/unit_description.hpp"
#include "sched/executive.hpp"
#include "sched/simulated_clock.hpp"

namespace procam::console {

struct SimUnitOptions {
  std::string unit_file;          // hw/units/default.yaml
  std::string installation_file;  // hw/installations/office1998.yaml: the same devices by name
  // Wall time spent per simulated frame (the simulated clock otherwise runs thousands of frames a
  // second): 16667 us for a unit that looks live in a browser, less in tests.
  std::chrono::microseconds pace{1000};
};

// The slot words (bit k lit in slot k) of an 8-bit grey image shown as a test pattern:
// level v lights the first round(v * planes / 255) planes.
cv::Mat thermometerWords(const cv::Mat& grey, int planes);

class SimulatedConsoleUnit final : public ConsoleBackend {
 public:
  static std::expected<std::unique_ptr<SimulatedConsoleUnit>, std::string> create(
      SimUnitOptions options);
  ~SimulatedConsoleUnit() override;

  void start();  // runs the executive until stop()
  void stop();

  // What projector p shows during `frame` (CV_32SC1 words; empty = dark).
  cv::Mat displayedWords(int projector, std::int64_t frame);
  // The first frame the projector's last test pattern was shown in (nullopt: none yet).
  std::optional<std::int64_t> patternShownFrom(int projector) const;
  ExecutiveConsoleFeed& feed() { return feed_; }
  PictureStore& pictures() { return pictures_; }
  const hw::UnitDescription& unit() const { return unit_; }

  ConsoleStatus status() override;
  sched::SlotPlan plan() override { return plan_; }
  double frameRateHz() override { return unit_.timing.frame_rate_hz; }
  LatencyView latency() override { return feed_.latency(); }
  std::vector<TaskView> tasks() override { return feed_.tasks(); }
  std::vector<CounterSample> counters() override { return feed_.counters(); }
  std::vector<ResidualView> residuals() override { return pictures_.residuals(); }
  std::optional<std::string> image(ImageKind kind, int index) override {
    return pictures_.png(kind, index);
  }
  std::expected<void, std::string> action(const ActionRequest& request) override;

 private:
  SimulatedConsoleUnit() = default;
  void render(const sched::TaskContext& ctx);       // worker: applies what the actions asked
  void diagnostics(const sched::TaskContext& ctx);  // worker: feed and camera pictures

  struct ProjectorState {
    cv::Mat pattern;  // words of the current test pattern; empty: none
    bool dirty = false;
    std::optional<std::int64_t> shown_from;
  };

  SimUnitOptions options_;
  hw::UnitDescription unit_;
  sched::SlotPlan plan_;
  std::unique_ptr<hw::sim::OfficeWorld> world_;
  std::unique_ptr<hw::sim::LightTransport> light_;
  sched::SimulatedClock clock_;
  std::unique_ptr<sched::Executive> exec_;
  ExecutiveConsoleFeed feed_;
  PictureStore pictures_;
  std::thread thread_;

  mutable std::mutex mu_;  // projectors_, paused_, mode_
  std::vector<ProjectorState> projectors_;
  bool paused_ = false, repaint_ = false;

  std::mutex light_mu_;  // the light transport: the worker, and readers of displayedWords
};

}  // namespace procam::console
