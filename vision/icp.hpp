#pragma once
// Iterative closest point refinement of a rigid transform between two clouds.
//   point-to-plane: Chen & Medioni (1992), linearised as in Low (2004): each pair contributes
//     n . (R p + T - q); converges in few iterations on surfaces with varied normals;
//   point-to-point: Besl & McKay (1992), closed-form update per iteration (Arun et al. 1987): the
//     plain baseline the benchmark compares against.
// Pairs are nearest neighbours within a distance that starts at max_distance_mm and then follows
// the residuals (3x the RMS, never below min_distance_mm), which rejects the non-overlapping part.
#include <cstddef>
#include <expected>
#include <string>

#include "vision/camera_model.hpp"
#include "vision/mesh.hpp"

namespace procam::vision {

enum class IcpMetric { kPointToPlane, kPointToPoint };

struct IcpOptions {
  IcpMetric metric = IcpMetric::kPointToPlane;
  int max_iterations = 60;
  double max_distance_mm = 60.0;
  double min_distance_mm = 2.0;
  std::size_t max_source_points = 20000;  // evenly subsampled
  double min_overlap = 0.05;              // fraction of source points paired, else an error
  double converged_rotation_rad = 1e-6;
  double converged_translation_mm = 1e-4;
};

struct IcpResult {
  Pose source_to_target;
  double rms_mm = 0;        // point-to-point over the final pairs
  double plane_rms_mm = 0;  // point-to-plane over the final pairs (needs target normals)
  std::size_t pairs = 0;
  double overlap = 0;  // pairs / source points used
  int iterations = 0;
  bool converged = false;
};

// target needs normals for point-to-plane (estimateNormals). Errors: empty clouds, no normals
// where needed, too little overlap, degenerate geometry.
std::expected<IcpResult, std::string> icp(const PointCloud& source, const PointCloud& target,
                                          const Pose& initial, const IcpOptions& options = {});

// Normals of an unorganised cloud from its k nearest neighbours (PCA), facing `viewpoint`.
void estimateNormals(PointCloud& cloud, int k = 12, const cv::Vec3f& viewpoint = {0, 0, 0});

}  // namespace procam::vision
