#pragma once
// The pieces of SurfaceModel that work on whole point maps: fusing the projectors' points of one
// camera, leaving out what an earlier camera already models, and meshing into the world frame.
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "vision/mesh.hpp"
#include "vision/simplify.hpp"

namespace procam::unit::detail {

// One pair's triangulated map (camera frame, CV_32FC3) and its ray gaps (CV_32F, or empty),
// with what its precision depends on: the projector's centre in the camera frame and its focal
// length (px). Without a focal length every point of the pair counts with the same weight.
struct PairPoints {
  const cv::Mat* points = nullptr;
  const cv::Mat* gap = nullptr;
  cv::Vec3d projector_centre{0, 0, 0};
  double projector_focal_px = 0;
};

struct FuseLimits {
  double max_gap_mm = 4.0;
  double tolerance_mm = 6.0;
  // One sigma of the decoded projector coordinate (px): measured 0.41 px at stripe centres
  // without sub-pixel refinement, 0.1-0.2 px with it (docs/surface_model_runtime.md).
  double code_sigma_px = 0.4;
  // Two points agree when their depths differ by at most max(tolerance_mm, agree_sigmas times
  // the sigma of their difference).
  double agree_sigmas = 3.0;
};

// Sigma (mm) of a pair's depth (camera z) at camera-frame point `p`: an angular code error of
// code_sigma_px / focal moves the point across the projector ray by distance x that angle, which
// along the camera ray is that over the sine of the triangulation angle. Infinity when the rays
// are parallel (no depth at all), 0 when the pair carries no focal length (unweighted).
double depthSigmaMm(const cv::Vec3f& p, const PairPoints& pair, double code_sigma_px);

// The rule per pixel (fuseOne in the .cpp): the group of agreeing points with the most projectors
// wins and is averaged by inverse depth variance; a minority that disagrees is dropped; a pixel
// where two disagreeing groups are equally many is left out (no point is better than a wrong
// one). Recomputes the fused camera-frame and world-frame points of the listed pixels (y * w + x;
// all pixels when empty). cam_points/world_points must already be CV_32FC3 of the camera size.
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
