#pragma once
// A unit description: what one projector-camera unit is made of (projectors, cameras, viewer),
// its timing facts for the plan validator, the plan it runs, its task table, frame-lock and
// real-time settings. Read from YAML (docs/unit_description.md lists every key); any problem in a
// file is reported as "FILE:LINE: key 'a.b': value 'X': expected ...", all problems at once, one a
// line. No exception leaves these functions.
#include <array>
#include <expected>
#include <string>
#include <vector>

#include "sched/frame_lock.hpp"
#include "sched/plan_builder.hpp"
#include "sched/realtime.hpp"
#include "sched/unit_timing.hpp"

namespace procam::hw {

struct ProjectorDescription {
  std::string name;
  int width = 0, height = 0;
  std::string controller = "generic";  // dlpc350, dlpc900, generic
  std::string usb;                     // "VVVV:PPPP" in hex, "" when not controlled over USB
  std::string frame_start_line;        // GPIO input "gpiochip0:17", "" when not wired
  std::string scanout_connector;       // KMS connector ("HDMI-A-1"), "" when simulated
};

struct CameraDescription {
  std::string name;
  int width = 0, height = 0;
  std::string backend;                // v4l2, libcamera, sim
  std::string device;                 // "/dev/video0", a libcamera id, or a simulated camera's name
  std::string trigger_line;           // GPIO output "gpiochip0:22", "" when not wired
  std::string pixel_format = "GREY";  // GREY, Y16, YUYV
  double gain = 1.0;                  // linear analogue gain
};

struct ViewerDescription {
  bool tracked = false;
  // Metres in the unit's world frame: the eye when untracked, the start position when tracked.
  std::array<double, 3> position_m{0.0, 0.0, 1.7};
};

struct SimulationDescription {
  // The installation file of the simulated office this unit belongs to (hw/installations/),
  // resolved against the unit file's folder when read: absolute and normalised, so it does not
  // depend on the working directory. "" when the unit names none (a real rig).
  std::string installation;
};

// The machine the unit's figures on a charged simulated clock stand for (DESIGN.md I11): its CPU
// and GPU against the machine the simulation runs on, and where those factors came from.
struct TargetDescription {
  std::string name = "this machine";  // e.g. "a Cortex-A72 board at 1.5 GHz"
  double cpu_scale = 1.0;             // unit seconds per host CPU second
  double gpu_scale = 1.0;             // unit seconds per host second of GL work
  std::string source;                 // how the factors were measured or whose figure they are
};

struct UnitDescription {
  std::string name;
  std::string description;
  std::string source_file;   // as given to loadUnitFile, or the name given to parseUnitText
  sched::UnitTiming timing;  // projectors and cameras in the same order as below
  sched::PlanRequest plan;
  std::vector<ProjectorDescription> projectors;
  std::vector<CameraDescription> cameras;
  ViewerDescription viewer;
  sched::FrameLockConfig lock;  // nominal_period follows timing.frame_rate_hz
  sched::RealtimeOptions realtime;
  SimulationDescription simulation;
  TargetDescription target;
};

std::expected<UnitDescription, std::string> loadUnitFile(const std::string& path);
// `name_for_messages` stands for the file name in messages and in source_file; relative paths in
// the text resolve against its folder (the working directory when it names none).
std::expected<UnitDescription, std::string> parseUnitText(const std::string& text,
                                                          const std::string& name_for_messages);

}  // namespace procam::hw
