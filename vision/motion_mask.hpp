#pragma once
// Motion inside a code set. A set of structured-light planes spans frames (22 in the scan stage,
// 22 a projector in the hidden plan's cycle); a pixel whose surface changed while its set was
// captured decodes bits of two surfaces, and its point belongs to neither: a person walking
// through a scan left a 1.6 m ghost in the model (docs/surface_model_runtime.md). These are the
// tests that find such pixels, shared by the dedicated scan (plane_scan.hpp) and the hidden
// scanning (hidden_scan_stream.hpp):
//  - the set's white and black references against references taken later (the same plane
//    again after the codes, or the same pair's next set): a pixel whose references differ
//    beyond the camera's noise saw another surface, or other light, at the two times;
//  - every code capture against the set's references: a plane lights a subset of the white
//    plane's pixels, so in a still office no capture is brighter than white or darker than
//    black beyond the noise; one that is saw something arrive (a person, nearer the projector
//    than the wall behind them, is usually much brighter).
// The noise is the camera's own, measured from the captures (two captures of the same plane
// differ only by noise where nothing moved), as a photon-transfer line: variance = read +
// gain x level (Janesick, "Photon Transfer", SPIE 2007; the EMVA 1288 standard's model).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"

namespace procam::vision {

struct MotionOptions {
  bool enabled = true;
  // A pixel differs when two captures disagree by more than k sigma of their difference
  // (sqrt 2 x one capture's noise). Five: over the ~6 million comparisons of a 640x480 set (20
  // codes and the references) a normal tail leaves about one false pixel.
  double k_sigma = 5.0;
  // Added to every threshold, in levels: the two captures are quantised independently.
  double margin_levels = 1.0;
  // Added in proportion to the level: the projector's light is taken as steady to 2 % between
  // captures a second apart (the noise estimate cannot see a slow drift of the source).
  double relative_margin = 0.02;
  // Hidden scanning: a set with more than this share of its decoded pixels masked is rejected
  // whole (the room's light changed, the camera's exposure changed: not something moving).
  double reject_fraction = 0.5;
  // Hidden scanning, pixels whose references changed since the pair's previous set: such a
  // pixel's capture of a code plane must be at its white or its black wherever its own decoded
  // coordinate lies at least this many camera pixels from the plane's nearest stripe edge (the
  // projector pixels to the edge over the projector pixels one camera pixel spans there, from
  // the decoded map's gradient); one between them saw the surface change during the set. Two:
  // the camera's defocus (sigma 0.5 px in the simulated office) and the pixel's own width leave
  // a still pixel partly lit only within about 1.5 pixels of an edge.
  double edge_margin_camera_pixels = 2.0;
  // The most projector pixels one camera pixel is taken to span where its codes do not vary
  // linearly across its neighbours: a pixel whose codes are mixed (its surface changed during the
  // set) has neighbours with unrelated codes and an arbitrarily large gradient, which would
  // excuse every plane; capped, it is still tested on the coarse planes away from their edges.
  // Where the codes are locally linear (a still surface, however oblique) the gradient is taken
  // as it is.
  double max_footprint_projector_pixels = 8.0;
};

// One capture's noise as a function of its level (grey levels of the camera's read-out).
struct NoiseModel {
  double read_var = 1.0 / 12.0;  // levels^2 at level 0 (at least the quantisation's 1/12)
  double gain = 0;               // levels^2 per level (shot noise)
  std::size_t samples = 0;       // pixel pairs the fit used
  double sigma(double level) const;
};

// Fits the noise line to pairs of captures of the same planes (a with b, a2 with b2; the second
// pair may be empty). Pixels are binned by level; per bin a variance robust to a minority of
// changed pixels (the mean square of the smallest 90 % of differences, scaled to a normal's)
// enters a least-squares line weighted by the bin's pixels.
NoiseModel estimateNoise(const cv::Mat& a, const cv::Mat& b, const cv::Mat& a2 = {},
                         const cv::Mat& b2 = {});

// The same from one code plane and its set's references, for a set with nothing to compare
// with, or whose ends are far apart in time: pixels the plane lights (above the midpoint)
// against white, the others against black. Use the coarsest plane, right after the references:
// its stripe edges, where a pixel is partly lit, are the fewest, and little moves in two frames.
NoiseModel estimateNoiseFromCode(const cv::Mat& code, const cv::Mat& white, const cv::Mat& black);

// The threshold two captures at `level` may differ by.
double motionThreshold(const NoiseModel& noise, const MotionOptions& options, double level);

// ORs into `mask` (CV_8U of the capture's size; allocated when empty) the pixels whose
// references changed: |white_after - white| or |black_after - black| beyond the threshold.
void markReferenceChange(const cv::Mat& white, const cv::Mat& black, const cv::Mat& white_after,
                         const cv::Mat& black_after, const NoiseModel& noise,
                         const MotionOptions& options, cv::Mat& mask);

// ORs into `mask` the pixels where a code capture is brighter than the white reference or
// darker than the black one beyond the threshold. Returns the pixels it newly marked.
std::size_t markOutsideReferences(const cv::Mat& capture, const cv::Mat& white,
                                  const cv::Mat& black, const NoiseModel& noise,
                                  const MotionOptions& options, cv::Mat& mask);

// ORs into `mask` the pixels selected by `only` (CV_8U, nonzero: check) where a capture lies
// beyond the threshold from both the white and the black reference: on a plane whose stripes are
// wide in the camera, a pixel that saw one surface all through is one or the other. Returns the
// pixels it newly marked.
std::size_t markBetweenReferences(const cv::Mat& capture, const cv::Mat& white,
                                  const cv::Mat& black, const cv::Mat& only,
                                  const NoiseModel& noise, const MotionOptions& options,
                                  cv::Mat& mask);

// Per projector pixel along the plane's axis (the stripes of a column plane are constant down a
// column, those of a row plane along a row), the distance in projector pixels from the pixel's
// centre to the nearest change of the plane's value or to the end of the image (where the light
// ends). `plane` CV_8UC1, projector size.
std::vector<float> stripeEdgeDistance(const cv::Mat& plane, Axis axis);

// The projector pixels one camera pixel spans at each pixel of a decoded coordinate map (CV_32F,
// NaN invalid): the gradient's magnitude from central differences (one-sided beside an invalid
// neighbour), at least 0.5; at most max_px unless both axes' differences are central and
// linear (second difference within half the first plus one projector pixel); max_px where no
// neighbour is valid. CV_32F. With `only` (CV_8U, coord's size) computed at its nonzero pixels
// alone, max_px elsewhere: the motion check needs it where pixels changed.
cv::Mat codeFootprint(const cv::Mat& coord, double max_px, const cv::Mat& only = {});

// The between test with the edges taken from the decoded codes: ORs into `mask` the pixels
// selected by `only` (CV_8U) and decoded (`coord` finite) whose coordinate lies at least
// edge_margin_camera_pixels (in camera pixels, through `footprint`) from the plane's nearest
// edge (`edge_distance`, stripeEdgeDistance of the plane) and whose capture lies beyond the
// threshold from both references. Returns the pixels it newly marked.
std::size_t markBetweenAwayFromEdges(const cv::Mat& capture, const cv::Mat& white,
                                     const cv::Mat& black, const cv::Mat& only,
                                     const cv::Mat& coord, const cv::Mat& footprint,
                                     const std::vector<float>& edge_distance,
                                     const NoiseModel& noise, const MotionOptions& options,
                                     cv::Mat& mask);

// Invalidates the masked pixels of decoded maps (codes NaN, mask and confidence 0). Returns how
// many of them had been decoded.
std::size_t applyMotionMask(const cv::Mat& mask, DecodeResult& maps);

// What a motion check found in one camera's view of one set.
struct MotionCheck {
  bool checked = false;           // false: no references to check against
  std::size_t flagged = 0;        // pixels that changed while the set was captured
  std::size_t dropped = 0;        // of them, pixels the decoder had decoded (now invalid)
  std::size_t decoded = 0;        // pixels decoded before the check
  std::size_t dropped_later = 0;  // dropped because they changed after the set (confirmScans)
  NoiseModel noise;               // the camera noise the thresholds came from
  std::string summary() const;    // "dropped 812 of 101,234 decoded pixels (read 0.21 ...)"
};

}  // namespace procam::vision
