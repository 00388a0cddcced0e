#pragma once
// A DLP controller's pattern sequencer, as the unit daemon sees it: program a slot plan as the
// controller's sequence, validate, start, stop, status, LED currents, firmware version. The
// DLPC350 driver (dlpc350.hpp) implements it; a DLPC900 driver would too.
#include <cstdint>
#include <string>

#include "drivers/error.hpp"
#include "sched/slot_plan.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

struct TriggerOutput {
  bool invert = false;
  sched::Nanos rising_delay{0};
  sched::Nanos falling_delay{0};  // TRIG_OUT_1 only
};

// How the plan's frames are timed on the controller.
struct SequenceTiming {
  sched::Nanos frame_period{16'666'667};  // the video frame (VSYNC) period
  // 0: each plane's exposure equals its period (the slot). Otherwise shorter by >= the dark gap.
  sched::Nanos plane_exposure{0};
  TriggerOutput trig_out1;  // frames each plane's exposure
  TriggerOutput trig_out2;  // marks the start of each 24-plane frame
};

struct ProjectorStatus {
  bool running = false;
  std::uint8_t hardware = 0, system = 0, main = 0;  // raw status bytes
  std::string text;                                 // decoded, for people
};

struct LedCurrents {
  std::uint8_t red = 0, green = 0, blue = 0;  // the controller's raw codes
};

class ProjectorController {
 public:
  virtual ~ProjectorController() = default;
  // Programs projector `projector` of the plan (stopping the sequence first), validates it and
  // leaves it stopped; start() runs it.
  virtual Result<void> programPlan(const sched::SlotPlan& plan, int projector,
                                   const SequenceTiming& timing) = 0;
  virtual Result<void> validate() = 0;
  virtual Result<void> start() = 0;
  virtual Result<void> stop() = 0;
  virtual Result<ProjectorStatus> status() = 0;
  virtual Result<void> setLedCurrents(const LedCurrents& currents) = 0;
  virtual Result<std::string> firmwareVersion() = 0;
  virtual std::string describe() const = 0;
};

}  // namespace procam::drivers
