#include "firmware_host/console/console_json.hpp"

#include "sched/frame_grid.hpp"

namespace procam::console {

using nlohmann::json;

nlohmann::json statusJson(const ConsoleStatus& s) {
  json backends = json::array();
  for (const auto& b : s.backends)
    backends.push_back({{"device", b.device}, {"backend", b.backend}});
  return {{"unit", s.unit},
          {"mode", s.mode},
          {"progress", s.progress},
          {"uptime_s", s.uptime_s},
          {"frames", s.frames},
          {"frame_lock",
           {{"state", s.lock_state},
            {"phase_error_us", s.lock_phase_error_us},
            {"period_us", s.lock_period_us}}},
          {"projectors", s.projectors},
          {"cameras", s.cameras},
          {"backends", backends},
          {"errors", s.errors},
          {"viewer", s.viewer}};
}

nlohmann::json planJson(const sched::SlotPlan& plan, double frame_rate_hz) {
  const sched::Nanos period = sched::framePeriodForRate(frame_rate_hz);
  json starts = json::array();
  for (int k = 0; k <= plan.slots_per_frame; ++k)
    starts.push_back(static_cast<double>(period.count() * k / plan.slots_per_frame) / 1000.0);
  json frames = json::array();
  for (const auto& f : plan.frames) {
    json projectors = json::array();
    for (const auto& slots : f.projectors) {
      json roles = json::array();
      for (const auto& s : slots)
        roles.push_back({{"role", sched::roleName(s.role)},
                         {"leds", sched::ledName(s.leds)},
                         {"index", s.index}});
      projectors.push_back(roles);
    }
    json triggers = json::array();
    for (const auto& t : f.triggers)
      triggers.push_back({{"slot", t.slot},
                          {"camera", t.camera},
                          {"projector", t.projector},
                          {"offset_us", sched::toMicros(t.offset)},
                          {"exposure_us", sched::toMicros(t.exposure)}});
    frames.push_back({{"projectors", projectors}, {"triggers", triggers}});
  }
  return {{"kind", sched::planKindName(plan.kind)},
          {"slots_per_frame", plan.slots_per_frame},
          {"projectors", plan.projectors},
          {"cameras", plan.cameras},
          {"code_patterns", plan.code_patterns},
          {"imperceptible", plan.imperceptible},
          {"frame_rate_hz", frame_rate_hz},
          {"frame_period_us", sched::toMicros(period)},
          {"slot_start_us", starts},
          {"frames", frames}};
}

nlohmann::json latencyJson(const LatencyView& v) {
  json buckets = json::array();
  for (const auto& b : v.buckets) buckets.push_back({b.us, b.count});
  return {{"count", v.count},   {"overflow", v.overflow}, {"min_us", v.min_us},
          {"avg_us", v.avg_us}, {"p99_us", v.p99_us},     {"max_us", v.max_us},
          {"bucket_us", 1},     {"buckets", buckets}};
}

nlohmann::json tasksJson(const std::vector<TaskView>& tasks) {
  json out = json::array();
  for (const auto& t : tasks)
    out.push_back({{"name", t.name},
                   {"runs", t.runs},
                   {"overruns", t.overruns},
                   {"slips", t.slips},
                   {"deferred", t.deferred},
                   {"budget_us", t.budget_us},
                   {"mean_us", t.mean_us},
                   {"p50_us", t.p50_us},
                   {"p99_us", t.p99_us},
                   {"max_us", t.max_us}});
  return {{"tasks", out}};
}

nlohmann::json countersJson(const std::vector<CounterSample>& samples) {
  json out = json::array();
  for (const auto& c : samples)
    out.push_back({{"frame", c.frame},
                   {"t_s", c.t_s},
                   {"overruns", c.overruns},
                   {"slips", c.slips},
                   {"invalidated", c.invalidated},
                   {"dropped_frames", c.dropped_frames},
                   {"usb_errors", c.usb_errors}});
  return {{"samples", out}};
}

nlohmann::json residualsJson(const std::vector<ResidualView>& views) {
  json out = json::array();
  for (const auto& v : views)
    out.push_back(
        {{"view", v.view}, {"rms_px", v.rms_px}, {"max_px", v.max_px}, {"points", v.points}});
  return {{"views", out}};
}

}  // namespace procam::console
