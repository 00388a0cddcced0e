#pragma once
// Keeping the model current: compare each new code set (or depth map, or image of a projected
// random texture) with the reference the model was built from, and sort what differs into
//   drift   - one smooth displacement of the whole view (the projector or camera moved: the
//             calibration, not the office, changed), fitted robustly as a homography of the
//             projector's coordinates (exact for a projector turning about its centre, which is
//             how a mount creeps) or a shift of the image (texture mode);
//   change  - connected regions that differ beyond k sigma of the measurement noise after the
//             drift is removed (an object moved: these pixels drive the sparse re-triangulation,
//             TriangulationTable::update);
//   noise   - isolated pixels beyond k sigma, smaller than a region.
#include <cstddef>
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

enum class ChangeKind { kNone, kNoise, kSurfaceChanged, kDrift, kDriftAndChange };
const char* changeKindName(ChangeKind k);

struct ChangeOptions {
  double noise =
      0.3;  // one sigma of the measurement: projector px (codes), mm (depth), grey levels (texture)
  // A pixel differs when before and after disagree by more than k sigma of their difference
  // (sqrt 2 noise per coordinate: both are measurements).
  double k_sigma = 4.0;
  int min_region_px = 25;           // smaller connected groups are noise
  double drift_min = 0.5;           // a fitted displacement below this (same units) is no drift
  double drift_min_fraction = 0.6;  // ... and it must explain this fraction of the view
  // Texture mode: windows whose zero-mean normalised cross-correlation falls below this differ.
  double min_zncc = 0.6;
  int zncc_window_px = 9;
};

struct ChangeRegion {
  cv::Rect box;
  int area = 0;
};

struct ChangeReport {
  ChangeKind kind = ChangeKind::kNone;
  // Drift as a homography: new = H old, for codes in projector (col, row), for images in pixels.
  cv::Matx33d drift = cv::Matx33d::eye();
  double drift_magnitude = 0;        // RMS displacement of the fitted drift over the view
  cv::Mat changed;                   // CV_8U, 255 in change regions
  std::vector<std::int32_t> pixels;  // changed pixels, y * width + x (sparse update order)
  std::vector<ChangeRegion> regions;
  std::size_t noisy_pixels = 0;
  std::size_t compared = 0;  // pixels valid in both
};

// Code maps (CV_32F, NaN invalid) of one camera and projector, before and after. A pixel that
// became valid or invalid is a difference too (something now casts or fills a shadow).
std::expected<ChangeReport, std::string> detectCodeChange(const cv::Mat& ref_col,
                                                          const cv::Mat& ref_row,
                                                          const cv::Mat& new_col,
                                                          const cv::Mat& new_row,
                                                          const ChangeOptions& options = {});

// Point maps (CV_32FC3, camera frame): differences in range, options.noise in mm. No drift
// model (a moved camera shows as drift in the code or texture comparisons).
std::expected<ChangeReport, std::string> detectDepthChange(const cv::Mat& ref_points,
                                                           const cv::Mat& new_points,
                                                           const ChangeOptions& options = {});

// Projected random texture mode, for change between full scans: two camera images (8 or 16 bit,
// or float) of the same projected texture. Drift is the global image shift (phase correlation);
// change is where local ZNCC, after removing the shift, falls below min_zncc on textured pixels.
std::expected<ChangeReport, std::string> detectTextureChange(const cv::Mat& ref_image,
                                                             const cv::Mat& new_image,
                                                             const ChangeOptions& options = {});

// A binary random dot texture for the projector (CV_8U 0/255), blocks of dot_px pixels, seeded.
cv::Mat makeRandomTexture(cv::Size size, int dot_px = 4, std::uint64_t seed = 1);

}  // namespace procam::vision
