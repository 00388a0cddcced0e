#pragma once
// Sub-pixel refinement of decoded stripe coordinates. Integer decoding knows only which stripe
// lit a pixel, so its coordinate is the stripe centre (quantisation error up to half a stripe).
// This finds where each stripe boundary lies in the image to a fraction of a pixel (the zero
// crossing of pattern minus complement of the bit that flips there) and fits the projector
// coordinate as a line through the boundaries near each pixel.
// See docs/decoding.md for the method and its limits.
#include <array>
#include <expected>
#include <string>

#include <opencv2/core.hpp>

#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"

namespace procam::vision {

// The captures behind each bit. A bit without a complement is measured against the white/black
// midpoint, so white and black must then be given.
struct SubpixelFrames {
  std::array<std::array<cv::Mat, 16>, kAxisCount> pattern;
  std::array<std::array<cv::Mat, 16>, kAxisCount> complement;
  cv::Mat white, black;
};

// Replaces the stripe-centre coordinates of result.col / result.row in place, each from a line
// fitted to the stripe boundaries within `radius` pixels along the scan; invalid pixels and
// pixels with fewer than two boundaries around them keep their value.
std::expected<void, std::string> refineSubpixel(const CodeSpec& spec, const SubpixelFrames& frames,
                                                DecodeResult& result, int radius = 3);

}  // namespace procam::vision
