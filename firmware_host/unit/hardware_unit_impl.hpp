#pragma once
// HardwareUnit's state, shared by its two halves: hardware_unit_open.cpp (opening the unit's
// devices and reporting the missing ones) and hardware_unit.cpp (running the task table).
// Internal to firmware_host/unit.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/dlpc350.hpp"
#include "drivers/frame_matcher.hpp"
#include "drivers/gpio_edge_source.hpp"
#include "drivers/gpio_trigger_sink.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "firmware_host/unit/unit_run_loop.hpp"
#include "firmware_host/unit/unit_task_table.hpp"

namespace procam::unit {

// The real devices for the unit's run loop (unit_run_loop.hpp): scanout threads for the frames,
// the GPIO frame-start input for the lock.
struct HardwareUnit::Impl final : UnitRunDevices {
  struct CameraRig {
    std::unique_ptr<drivers::Camera> driver;
    std::unique_ptr<drivers::FrameMatcher> matcher;
    sched::Nanos exposure{0};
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

  HardwareCounters hc;
  std::uint64_t edges_before = 0;  // frame-start edges read when the run began
  std::unique_ptr<UnitRunLoop> loop;
  std::string no_failure;  // hardware's device errors are counted, never a run's end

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
  // Makes the run loop over the opened devices.
  void connectLoop();

  // UnitRunDevices
  std::expected<sched::EdgeSource*, std::string> beginRun(std::int64_t base,
                                                          const FrameSource& source) override;
  void present(std::int64_t unit_frame, const sched::FramePlan& next, sched::TimePoint start,
               const FrameSource& source, UnitStats& stats) override;
  void endRun(UnitStats& stats) override;
  void pollControllers(UnitStats& stats) override;
  void addCounters(UnitStats& stats) const override;
  const std::string& failure() const override { return no_failure; }
};

}  // namespace procam::unit
