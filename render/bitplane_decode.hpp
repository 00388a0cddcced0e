#pragma once
// CPU reading of packed 24-bit frames (tests, simulators, the diagnostics preview): one slot's
// binary plane, and the light a group of slots adds up to. Uses plane_order.hpp like the packer.
#include <opencv2/core.hpp>

#include "sched/slot_plan.hpp"

namespace procam::render {

// packed: CV_8UC4 (R, G, B, A byte order, as readRgba returns) or CV_8UC3 (R, G, B).
// Returns CV_8U 0/1.
cv::Mat planeBits(const cv::Mat& packed, int slot);
// Number of lit planes per pixel among the slots whose role and LEDs match (CV_32S): the display
// level of an LED group when `roles` lists Display (and Pattern for embedded planes).
cv::Mat countLit(const cv::Mat& packed, const std::vector<sched::Slot>& slots,
                 std::initializer_list<sched::SlotRole> roles, std::uint8_t leds);

}  // namespace procam::render
