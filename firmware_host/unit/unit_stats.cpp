// The unit's counters as text, for the job's report and the console.
#include <string>

#include "firmware_host/unit/unit_types.hpp"

namespace procam::unit {

std::string UnitStats::report() const {
  std::string r;
  auto line = [&](const char* what, std::uint64_t v) {
    r += "  ";
    r += what;
    r += ": " + std::to_string(v) + "\n";
  };
  r += "simulated unit: " + std::to_string(frames) + " frames in " + std::to_string(runs) +
       " run(s)\n";
  line("projector frames presented", presents);
  line("presents repeated (source had none)", present_repeats);
  line("presents refused (projector absent)", present_refused);
  line("projector losses / returns", projector_losses);
  r.back() = ' ';
  r += "/ " + std::to_string(projector_returns) + "\n";
  line("captures", captures);
  line("captures valid", captures_valid);
  line("invalid: frame lock not locked", invalid_unlocked);
  line("invalid: late trigger", invalid_late);
  line("invalid: unmatched", invalid_unmatched);
  line("missed triggers", missed_triggers);
  line("sequence drops (driver)", sequence_drops);
  line("sensor drops (injected)", sensor_drops);
  line("camera stalls / restarts / recoveries", camera_stalls);
  r.back() = ' ';
  r += "/ " + std::to_string(camera_restarts) + " / " + std::to_string(camera_recoveries) + "\n";
  line("USB errors", usb_errors);
  line("controller reconnects", controller_reconnects);
  line("controller reprograms", controller_reprograms);
  line("triggers", triggers);
  line("triggers late", triggers_late);
  line("triggers of skipped frames", triggers_skipped);
  line("frames skipped", static_cast<std::uint64_t>(frames_skipped));
  line("injected late wakes", injected_late_wakes);
  return r;
}

}  // namespace procam::unit
