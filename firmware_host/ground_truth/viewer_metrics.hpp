#pragma once
// What the tracked viewer sees, against what the unit meant them to see.
//
// Grey levels. The simulated eye (hw::sim::LightTransport::eyeImage) gives radiance: ambient x
// albedo plus each projector's light x fall-off x albedo (x the board's sheen). The display shows
// white light only (display_leds w): a drive pixel's light is the mean of its three linear drive
// codes. So the viewer's image is mapped to the desired image's terms per pixel by
//     v = (E_content - E_black) / (E_white - E_black)
// where E_white and E_black are the eye images of a white and a black desired image rendered and
// shown through the same projectors, path and plan (so albedo, fall-off, shadows, the blend
// weights, the ambient light, the mirrors' leak and the constant light of the hidden pattern
// pairs all cancel), and the desired image by d = mean over B, G, R of its sRGB-decoded channels.
// Both are then sRGB-encoded to 0..255 grey levels (the desired image's encoding) and compared.
//
// Covered pixels: E_white - E_black at least min_light_fraction of its 99th percentile over the
// image (projector light reaches the point), optionally intersected with a caller's mask (e.g.
// displaySurfacePixels: the eye sees the display surface, not the walking person), then eroded
// by erode_px so the one-pixel seams of coverage and occlusion edges do not count.
#include <cstddef>
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"
#include "render/pinhole_view.hpp"

namespace procam::unit {

// The simulation's eye for a renderer eye view (same K, size and pose).
hw::sim::EyeView simEye(const render::PinholeView& view);

// Shows packed[j] on projector j for projector frame `frame` (renderer-packed frames need the
// light transport built with rendererPlaneWord) and returns the eye image of that frame, seen in
// its middle (the world, and so the walking person, at that time).
std::expected<cv::Mat, std::string> viewFrame(hw::sim::LightTransport& light,
                                              const std::vector<cv::Mat>& packed,
                                              const hw::sim::EyeView& eye, std::int64_t frame);

// CV_8U 255 where the eye ray first hits a surface of an object that does not walk (the room,
// the desk, the board, the poster), 0 where it hits a walking object or nothing. At the world's
// current time.
cv::Mat displaySurfacePixels(const hw::sim::OfficeWorld& world, const hw::sim::EyeView& eye);

struct CoverageOptions {
  double min_light_fraction = 0.1;
  int erode_px = 1;
};
cv::Mat coveredPixels(const cv::Mat& white, const cv::Mat& black, const CoverageOptions& options,
                      const cv::Mat& also = {});

// v above (CV_32F; 0 where E_white <= E_black).
cv::Mat viewerLinear(const cv::Mat& content, const cv::Mat& white, const cv::Mat& black);
// d above (CV_32F) from a CV_8UC3 BGR sRGB image.
cv::Mat desiredLinear(const cv::Mat& desired_bgr);
// sRGB encoding to grey levels 0..255 (CV_32F, not rounded; values above 1 extend the curve).
cv::Mat greyLevels(const cv::Mat& linear);

struct PsnrFigures {
  double psnr_db = 0;  // 10 log10(255^2 / MSE) over the mask
  double rms_levels = 0;
  double mean_abs_levels = 0;
  std::size_t pixels = 0;
};
PsnrFigures psnr(const cv::Mat& levels, const cv::Mat& reference_levels, const cv::Mat& mask);

// An independent measure (issue 21): the eye's raw image (CV_32F, the light it took in) matched
// to the desired linear image by one gain and one offset for the whole image (least squares over
// `mask`), instead of viewerLinear's per-pixel normalisation by the eye's white and black images,
// which divides out what blending and brightness get wrong. Returns the matched image, linear
// (CV_32F, not below 0), for greyLevels and psnr.
struct GainOffset {
  double gain = 0, offset = 0;
};
GainOffset fitGainOffset(const cv::Mat& raw, const cv::Mat& desired_linear, const cv::Mat& mask);
cv::Mat applyGainOffset(const cv::Mat& raw, const GainOffset& fit);

struct GreyDifference {
  double max_levels = 0, mean_levels = 0;
  std::size_t pixels = 0;
};
GreyDifference greyDifference(const cv::Mat& a_levels, const cv::Mat& b_levels,
                              const cv::Mat& mask);

// Blend uniformity as the viewer sees it. singles[j]: the eye image with projector j alone
// showing white (the others black, same plan); white: all projectors showing the blended white.
// Per pixel, s = (E_white - E_black) / mean_j (E_j - E_black) over the projectors j that light
// it: with alphas summing to one and projectors of equal light s = 1; unblended overlaps give
// the number of projectors. Bounds: with alphas summing to one, E_white - E_black lies between
// the least and the most of the single projectors' lights.
struct BlendUniformity {
  std::size_t single_pixels = 0;   // lit by one projector
  std::size_t overlap_pixels = 0;  // lit by two or more
  double overlap_mean = 0, overlap_p05 = 0, overlap_p95 = 0;
  double single_mean = 0;
  double overlap_within_10pct = 0;   // fraction of overlap pixels with |s - 1| <= 0.1
  double overlap_within_bounds = 0;  // fraction between min_j and max_j (2 % slack)
};
BlendUniformity blendUniformity(const cv::Mat& white, const cv::Mat& black,
                                const std::vector<cv::Mat>& singles, const cv::Mat& mask,
                                double min_light_fraction = 0.1);

// For the report: viewer (left) and desired (right) grey levels side by side, uncovered pixels
// of the viewer's half dark red. CV_8UC3.
cv::Mat sideBySide(const cv::Mat& viewer_levels, const cv::Mat& desired_levels,
                   const cv::Mat& mask);
// The number of lit projectors per pixel as a colour map (0 black, 1 grey, 2 blue, 3+ red).
cv::Mat overlapMap(const cv::Mat& black, const std::vector<cv::Mat>& singles,
                   double min_light_fraction = 0.1);

}  // namespace procam::unit
