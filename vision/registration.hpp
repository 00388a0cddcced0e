#pragma once
// Registration of the depth maps of several cameras ("zipping", after the 1998 system): camera
// pixels in two cameras that decoded the same projector column and row see the same surface
// point, which gives 3D-3D correspondences without any prior pose; a robust closed-form rigid
// fit (RANSAC over Arun/Umeyama least squares) then point-to-plane ICP makes it precise. Clouds
// without codes are registered by ICP alone from an approximate pose.
#include <cstddef>
#include <cstdint>
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/icp.hpp"
#include "vision/mesh.hpp"

namespace procam::vision {

struct PointPair {
  cv::Vec3d a, b;  // the same surface point in camera A's and camera B's frame (mm)
};

// One camera's view of one projector's codes: decoded maps and its triangulated point map.
struct CodedView {
  cv::Mat col, row;  // CV_32F, NaN invalid
  cv::Mat points;    // CV_32FC3, camera frame, NaN invalid
};

// Pixels binned by projector cell (cell_px projector pixels square), each side's points averaged
// per cell; pairs for the cells both cameras saw. Errors: map types or sizes.
std::expected<std::vector<PointPair>, std::string> matchSharedCodes(const CodedView& a,
                                                                    const CodedView& b,
                                                                    double cell_px = 2.0);

struct RansacOptions {
  double inlier_mm = 10.0;
  int max_iterations = 2000;
  double confidence = 0.999;
  std::size_t min_inliers = 30;
  std::uint64_t seed = 1;
};

struct RigidFit {
  Pose a_to_b;
  double rms_mm = 0;  // over inliers
  std::vector<std::size_t> inliers;
};

// Fails with a clear message when fewer than min_inliers pairs agree (no overlap, wrong codes).
std::expected<RigidFit, std::string> ransacRigid(const std::vector<PointPair>& pairs,
                                                 const RansacOptions& options = {});

struct RegistrationOptions {
  RansacOptions ransac{};
  IcpOptions icp{};
  double cell_px = 2.0;
};

struct Registration {
  Pose a_to_b;                 // X_b = R X_a + T
  std::size_t code_pairs = 0;  // shared projector cells
  std::size_t code_inliers = 0;
  double code_rms_mm = 0;
  IcpResult icp;  // the refinement (rms, pairs, overlap)
};

// From the codes of one projector seen by both cameras; `approximate` (e.g. the calibrated pose)
// is only used to sanity-check: when given, a code fit further than 100 mm / 10 degrees from it
// is reported as an error rather than returned.
std::expected<Registration, std::string> registerFromCodes(
    const CodedView& a, const CodedView& b, const std::optional<Pose>& approximate = std::nullopt,
    const RegistrationOptions& options = {});

// Clouds only: ICP (point-to-plane; target normals estimated when missing) from `initial`.
std::expected<Registration, std::string> registerClouds(const PointCloud& a, const PointCloud& b,
                                                        const Pose& initial,
                                                        const RegistrationOptions& options = {});

// Adds `cloud` (already in the model's frame) to `model` without doubling surfaces: a point within
// fuse_mm of a model point whose normal agrees (within 45 degrees, when both have normals) is
// averaged into it; others are appended. fuse_mm <= 0: 1.5 x the model's median spacing.
// Returns how many points were fused.
std::size_t mergeInto(PointCloud& model, const PointCloud& cloud, double fuse_mm = 0);

// Median distance from a point to its nearest neighbour (on a sample).
double medianSpacing(const PointCloud& cloud);

}  // namespace procam::vision
