#pragma once
// Simplification of an organised depth map into the renderer's triangle mesh, after the two
// passes of the 1998 office-of-the-future system (Raskar et al.): a curvature pass (surface
// variation of a local tangent-plane fit) marks edges and strongly curved points to keep, then a
// Euclidean distance pass eliminates every point that lies within epsilon of the simplified
// surface. The surface is an adaptive quadtree over the image grid whose leaves are triangulated
// through their corner points (and the corners of smaller neighbours on their edges, so there are
// no cracks); a leaf is split until every input point it covers is within epsilon of its
// triangles. Vertices are input points. Pixels that do not belong to the same surface
// (sameSurface) are never joined, so depth discontinuities stay open: foreground and background
// are separate surfaces, and no triangle bridges them.
#include <cstddef>
#include <expected>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "vision/local_plane.hpp"
#include "vision/mesh.hpp"

namespace procam::vision {

struct SimplifyOptions {
  double epsilon_mm = 1.0;            // maximum distance of any covered input point to the mesh
  double discontinuity_factor = 4.0;  // see sameSurface
  // Curvature pass: pixels whose surface variation exceeds this are features, and no leaf larger
  // than feature_block_px cells may contain one. 0.01 is about a 90-degree crease seen over a
  // 5x5 window's border row.
  double curvature_threshold = 0.01;
  int feature_block_px = 2;
  int max_block_px = 64;  // root leaves (power of two)
  LocalPlaneOptions planes{};
  // Called with the fraction done (0..1) between stages; may be empty.
  std::function<void(double)> progress{};
};

struct SimplifyStats {
  std::size_t points_in = 0;  // valid points of the map
  std::size_t vertices_out = 0;
  std::size_t triangles_out = 0;
  std::size_t uncovered = 0;       // valid points on no triangle (isolated pixels, 1-pixel slivers)
  std::size_t feature_points = 0;  // marked by the curvature pass
  double elimination = 0;          // 1 - vertices_out / points_in
  double max_deviation_mm = 0;     // over covered points, measured on the final mesh
  double rms_deviation_mm = 0;
  int rounds = 0;  // crack-repair rounds
};

struct SimplifyResult {
  TriangleMesh mesh;  // camera frame; mesh.pixel gives each vertex's pixel
  SimplifyStats stats;
  cv::Mat deviation;  // CV_32F per pixel (mm); NaN where invalid or uncovered
};

// points: CV_32FC3 organised map (mm, camera frame), NaN invalid. Errors: wrong type, fewer than
// 2x2 pixels, no valid point, epsilon not positive.
std::expected<SimplifyResult, std::string> simplifyPointMap(const cv::Mat& points,
                                                            const SimplifyOptions& options = {});

// The full-resolution organised mesh (two triangles per 2x2 cell where all four pixels lie on one
// surface, one where three do): the input of a general-purpose simplifier, and the reference.
TriangleMesh organisedMesh(const cv::Mat& points, double discontinuity_factor = 4.0);

}  // namespace procam::vision
