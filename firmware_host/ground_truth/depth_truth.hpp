#pragma once
// How far the model is from the simulated office: per camera pixel, the depth of the model's
// point along the true camera's z against the light transport's true depth, summarised per
// installation surface ("object.part", the scene's names) as RMS and 99th percentile, and drawn
// as a false-colour image for the run's report.md.
#include <cstddef>
#include <expected>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/light_transport.hpp"
#include "vision/camera_model.hpp"

namespace procam::unit {

struct DepthErrorStats {
  std::string surface;     // "object.part", or "all"
  std::size_t pixels = 0;  // compared pixels
  double mean_mm = 0;      // signed: model farther than the truth is positive
  double rms_mm = 0;
  double p99_mm = 0;  // of |error|
};

// Pixels on a depth edge (a 3x3 neighbour sees another surface, or a depth more than 2% away)
// straddle two surfaces: the camera's defocus mixes them, so the pixel has no one true depth.
// They are summarised apart ("edges") and left out of the per-surface figures and "all".
struct DepthErrorReport {
  std::string camera;
  std::vector<DepthErrorStats> surfaces;  // by name; surfaces with fewer than min_pixels left out
  DepthErrorStats all;
  DepthErrorStats edges;
  std::size_t truth_pixels = 0;  // pixels that see a surface, off edges
  std::size_t model_pixels = 0;  // pixels where the model has a point
  cv::Mat error_mm;              // CV_32F model depth - true depth; NaN where not compared

  const DepthErrorStats* find(const std::string& surface) const;
  double coverage() const {
    return truth_pixels ? static_cast<double>(all.pixels) / static_cast<double>(truth_pixels) : 0;
  }
};

// world_points: the model's CV_32FC3 world-frame map of one camera (NaN none); true_depth CV_32F
// and true_surfaces CV_32S of the same size (hw::sim::LightTransport's ground truth);
// world_to_camera the camera's true pose. `surface_name` names a surface id.
std::expected<DepthErrorReport, std::string> depthError(
    const std::string& camera_name, const cv::Mat& world_points,
    const vision::Pose& world_to_camera, const cv::Mat& true_depth, const cv::Mat& true_surfaces,
    const std::function<std::string(int)>& surface_name, std::size_t min_pixels = 200);

// The same against the simulation's current truth for `camera` (its true pose and names).
std::expected<DepthErrorReport, std::string> depthErrorInSimulation(hw::sim::LightTransport& light,
                                                                    int camera,
                                                                    const cv::Mat& world_points,
                                                                    std::size_t min_pixels = 200);

// Signed error as false colour: blue = model nearer than the truth, red = farther, saturating at
// +-range_mm; black where nothing was compared. 8-bit BGR PNG.
std::expected<void, std::string> writeDepthErrorPng(const std::filesystem::path& path,
                                                    const cv::Mat& error_mm, double range_mm);

// 255 where a pixel is on a depth edge (see DepthErrorReport), 0 elsewhere: CV_8U of the size of
// `true_depth` (CV_32F) and `true_surfaces` (CV_32S).
cv::Mat depthEdgeMask(const cv::Mat& true_depth, const cv::Mat& true_surfaces);

// A Markdown table (surface, pixels, mean, RMS, p99) of one or more reports, for report.md.
std::string depthErrorTable(const std::vector<DepthErrorReport>& reports);

}  // namespace procam::unit
