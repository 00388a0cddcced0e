#pragma once
// Batch decoding of 8-bit captures whose every bit is decided by pattern against complement (the
// usual case), row by row: the row's state (smallest margin, zero bits of the code words) stays
// in L1 while passes of up to 4 pairs update it 16 pixels at a time, then the finish writes the
// row's outputs. The steps are those of decode_simd.hpp, which the streaming decoder runs over
// its whole-image state, so both give the same bits. Every capture byte is read once.
#include <span>

#include <opencv2/core.hpp>

#include "vision/decode_plan.hpp"

namespace procam::vision::detail {

// Whether decodeFused handles this plan and these captures (8-bit, at least 16 pixels wide,
// complement decisions only, no relative margin); otherwise decode() runs the band decoder.
bool fusedApplies(const DecodePlan& plan, const cv::Mat& first);

// Captures in layout order, all of first's size and type (checked by decode()); fills `out`
// (prepared by prepareResult). No allocation beyond the result maps.
void decodeFused(const DecodePlan& plan, std::span<const cv::Mat> captures, DecodeResult& out);

}  // namespace procam::vision::detail
