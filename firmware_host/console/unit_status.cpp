#include "firmware_host/console/unit_status.hpp"

namespace procam::console {

void addExecutiveFigures(ConsoleStatus& s, const sched::ExecutiveStats& st) {
  s.frames = st.frames;
  s.lock_state = sched::lockStateName(st.lock_state);
  s.lock_phase_error_us = sched::toMicros(st.lock_phase_error);
  s.lock_period_us = st.lock_period_ns / 1000.0;
  for (const auto& t : st.tasks)
    if (t.overruns > 0)
      s.errors.push_back("task " + t.name + " overran its budget " + std::to_string(t.overruns) +
                         " time(s)");
  if (st.frames_skipped > 0)
    s.errors.push_back(std::to_string(st.frames_skipped) +
                       " frame(s) skipped: the real-time thread woke too late");
  if (st.ring_dropped > 0)
    s.errors.push_back(std::to_string(st.ring_dropped) + " statistics sample(s) dropped");
}

void addSimulatedDevices(ConsoleStatus& s, const hw::UnitDescription& desc,
                         const std::function<bool(int)>& has_controller) {
  for (std::size_t j = 0; j < desc.projectors.size(); ++j) {
    s.projectors.push_back(desc.projectors[j].name);
    s.backends.push_back({"projector " + desc.projectors[j].name,
                          has_controller(static_cast<int>(j))
                              ? "dlpc350 driver on a simulated controller (USB), office light"
                              : "sim (office light transport)"});
  }
  for (const auto& c : desc.cameras) {
    s.cameras.push_back(c.name);
    s.backends.push_back({"camera " + c.name, "v4l2 driver on a simulated sensor, GPIO trigger"});
  }
  s.backends.push_back({"clock", "simulated (lockstep)"});
}

std::string usbErrorsLine(std::uint64_t usb_errors, std::uint64_t reprograms) {
  if (usb_errors == 0) return "";
  return std::to_string(usb_errors) + " USB error(s) talking to the projector controllers (" +
         std::to_string(reprograms) + " reprogrammed after a power cycle)";
}

}  // namespace procam::console
