#pragma once
// The console's JSON vocabulary (docs/console.md): one function per API document, so the server,
// the page and `procam status` agree on field names.
#include <nlohmann/json.hpp>

#include "firmware_host/console/console_backend.hpp"

namespace procam::console {

nlohmann::json statusJson(const ConsoleStatus& s);
// The plan's cycle with each slot's role and LEDs, each trigger's slot, offset and exposure, and
// the slot start times within a frame (I1), so the page draws it to scale.
nlohmann::json planJson(const sched::SlotPlan& plan, double frame_rate_hz);
nlohmann::json latencyJson(const LatencyView& v);
nlohmann::json tasksJson(const std::vector<TaskView>& tasks);
nlohmann::json countersJson(const std::vector<CounterSample>& samples);
nlohmann::json residualsJson(const std::vector<ResidualView>& views);

}  // namespace procam::console
