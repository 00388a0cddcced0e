#pragma once
// The pieces of SurfaceModel that work on whole point maps: fusing the projectors' points of one
// camera, leaving out what an earlier camera already models, and meshing into the world frame.
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/unit_calibration.hpp"
#include "vision/mesh.hpp"
#include "vision/simplify.hpp"

namespace procam::unit::detail {

// One pair's triangulated map (camera frame, CV_32FC3) and its ray gaps (CV_32F, or empty).
struct PairPoints {
  const cv::Mat* points = nullptr;
  const cv::Mat* gap = nullptr;
};

struct FuseLimits {
  double max_gap_mm = 4.0;
  double tolerance_mm = 6.0;
};

// Recomputes the fused camera-frame and world-frame points of the listed pixels (y * w + x; all
// pixels when empty). cam_points/world_points must already be CV_32FC3 of the camera size.
void fusePixels(std::span<const PairPoints> pairs, const vision::Pose& camera_to_world,
                std::span<const std::int32_t> pixels, const FuseLimits& limits, cv::Mat& cam_points,
                cv::Mat& world_points);

// Camera `camera`'s fused camera-frame points, with NaN where a lower-numbered camera already
// has a point within `tolerance_mm` (the same surface seen twice).
cv::Mat ownedPoints(int camera, const UnitCalibration& calibration,
                    const std::vector<cv::Mat>& world_points, const cv::Mat& cam_points,
                    double tolerance_mm);

// The mesh's input: each point moved along its camera ray to the median depth of its 3x3
// neighbours on the same surface (within tolerance_mm of it). A median keeps edges and removes
// the single-pixel decoding outliers that would otherwise force the simplifier's quadtree down
// to single cells; on a plane it leaves the depth where it was (to first order) and cuts the
// noise to ~0.4 of its sigma. The model's own points (and their measured error) stay unfiltered.
cv::Mat medianAlongRays(const cv::Mat& cam_points, double tolerance_mm);

// Every camera's owned points, median-filtered, simplified and moved into the world frame, as one
// mesh; `stats` gets one entry per camera (zeros for a camera with nothing to mesh).
std::expected<vision::TriangleMesh, std::string> meshCameras(
    const UnitCalibration& calibration, const std::vector<cv::Mat>& world_points,
    const std::vector<cv::Mat>& cam_points, double overlap_tolerance_mm,
    const vision::SimplifyOptions& simplify, std::vector<vision::SimplifyStats>& stats);

}  // namespace procam::unit::detail
