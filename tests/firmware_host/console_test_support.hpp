#pragma once
// What the console's loopback tests share: the default unit in the 1998 office as a
// unit::SimUnit (the person standing still, as procamd asks while the unit measures; the
// technician's board parked in the room; the office's true devices as a calibration), a console
// and server over it for a whole test suite, and small readers of its answers.
#include <httplib.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "firmware_host/console/console_server.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"

namespace procam::console {

inline constexpr const char* kToken = "field-token-0042-x";

// Waits for a condition of the running simulation; the bound only guards against a hang (the
// wait ends as soon as the condition holds). Generous: under the sanitizers (Debug) the
// simulated unit takes over a second a frame, and 60 frames did not fit in a minute. Asks 25
// times a second: conditions that ask the server must stay under its limit of 50 a second.
template <class F>
bool eventually(F&& f, int seconds = 300) {
  for (int i = 0; i < seconds * 25; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  return false;
}

struct TestUnit {
  std::unique_ptr<unit::SimUnit> sim;
  unit::SimChessboard board;
  unit::UnitCalibration truth;  // the office's true devices
};
TestUnit makeUnit(unit::SimUnitOptions options = {});
// The office's true devices as a calibration (what a perfect calibrate stage would give).
unit::UnitCalibration worldCalibration(hw::sim::OfficeWorld& world);

// Bit k set for each display slot of one projector's frame.
std::uint32_t displayMask(const std::vector<sched::Slot>& slots);
cv::Mat decodePng(const std::string& body);

// One console (with the true calibration and the board) and its server for a test suite.
class ConsoleSuite : public ::testing::Test {
 protected:
  static void startConsole();
  static void stopConsole();
  static httplib::Client client();
  static nlohmann::json get(const std::string& path, int expect = 200);
  static httplib::Result post(const nlohmann::json& body, const std::string& token = kToken);
  static cv::Mat picture(const std::string& path);

  static inline TestUnit* unit_ = nullptr;
  static inline SimUnitConsole* console_ = nullptr;
  static inline ConsoleServer* server_ = nullptr;
};

// The console tests' fixture: one console and server for the whole suite, started before its
// first test and stopped after its last (a SimUnit takes seconds to warm up).
class ConsoleApi : public ConsoleSuite {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
};

}  // namespace procam::console
