#pragma once
// HardwareUnit's state, shared by its two halves: hardware_unit_open.cpp (opening the unit's
// devices and reporting the missing ones) and hardware_unit.cpp (running the task table).
// Internal to firmware_host/unit.
#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/dlpc350.hpp"
#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_edge_source.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "firmware_host/unit/capture_match.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "firmware_host/unit/unit_task_table.hpp"
#include "sched/executive.hpp"
#include "sched/frame_grid.hpp"

namespace procam::unit {

struct HardwareUnit::Impl {
  struct CameraRig {
    std::unique_ptr<drivers::Camera> driver;
    std::unique_ptr<drivers::FrameMatcher> matcher;
    sched::Nanos exposure{0};
    int dry_runs = 0;
    std::uint64_t fired_pending = 0;
    bool stalled = false;
  };
  struct ControllerRig {
    std::unique_ptr<drivers::Dlpc350> driver;
    bool lost = false;
  };

  hw::UnitDescription unit;
  sched::Clock* clock = nullptr;
  HardwareUnitOptions opt;
  UnitTaskNames tasks;
  sched::SlotPlan plan;
  drivers::SequenceTiming sequence_timing;
  std::map<std::string, std::unique_ptr<drivers::GpioChip>> chips;
  std::vector<CameraRig> cams;
  std::unique_ptr<drivers::GpioTriggerSink> sink;
  std::unique_ptr<drivers::GpioEdgeSource> edges;
  int edge_projector = -1;
  std::vector<ControllerRig> controllers;
  std::vector<std::unique_ptr<ScanoutHandoff>> scanouts;
  std::unique_ptr<CpuFrameComposer> composer;
  std::vector<std::string> device_lines;

  UnitStats st;
  HardwareCounters hc;
  LockMarks marks;
  std::int64_t next_frame = 0;
  std::optional<sched::FrameGrid> carried_grid;
  std::atomic<bool> stop{false};
  std::string realtime_warning;
  const RunHooks* hooks = nullptr;

  // Every problem of opening, one line each.
  std::vector<std::string> problems;
  void problem(const std::string& entry, const std::string& key, const std::string& value,
               const std::string& what, const std::string& expected) {
    problems.push_back(unit.source_file + ": " + entry + " " + key + " '" + value + "': " + what +
                       ": expected " + expected);
  }

  drivers::GpioChip* chip(const std::string& entry, const std::string& key, const LineSpec& line,
                          const std::string& value, const HardwareDevices& dev);
  void openCameras(const HardwareDevices& dev);
  void openProjectors(const HardwareDevices& dev);
  std::expected<void, std::string> execute(const sched::SlotPlan& p, std::int64_t frames,
                                           const RunHooks& hooks);
  void captureTask(std::int64_t base);
  void deliver(CameraRig& cam, int index, const drivers::CapturedFrame& frame, std::int64_t base);
  void presentTask(sched::Executive& exec, const sched::SlotPlan& p, std::int64_t f,
                   std::int64_t base);
  void diagnosticsTask();
  UnitStats snapshot() const;
};

}  // namespace procam::unit
