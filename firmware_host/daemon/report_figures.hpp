#pragma once
// Pictures for the run's report and the console: the slot plan as a timeline and the wake
// latency histogram. Drawn with OpenCV into BGR images so they can go straight to PNG.
#include <opencv2/core.hpp>

#include "sched/latency_histogram.hpp"
#include "sched/slot_plan.hpp"
#include "sched/unit_timing.hpp"

namespace procam::host {

// `frames` frames of the plan from frame 0: one lane per projector (slots coloured by role) and
// one per camera (each trigger's exposure drawn as a bar inside its slot).
cv::Mat drawSlotTimeline(const sched::SlotPlan& plan, const sched::UnitTiming& unit, int frames);

// Log-scaled counts per microsecond with the p99 and the maximum marked.
cv::Mat drawLatencyHistogram(const sched::LatencyHistogram& histogram);

}  // namespace procam::host
