#pragma once
// The unit's display-surface model at run time (issue 8): decoded code maps of every
// (camera, projector) pair, triangulated through each pair's table, fused per camera into one
// world-frame point map, and simplified into the mesh the renderer projects onto.
//
//   auto model = SurfaceModel::create(calibration);
//   model->build(maps);                    // the first full scan (plane_scan.hpp)
//   auto surface = model->surface();       // version 1, render::Mesh in the world frame
//   auto what = model->update(new_maps);   // later scans: only changed pixels are recomputed
//
// Publication is double-buffered: the mesh being built is never the one handed out; readers keep
// a shared_ptr to a finished, immutable surface while the next one is made, and each publication
// carries a version one higher than the last.
//
// Fusion. Per camera pixel, every projector that lit it gives a point on the pixel's ray, weighted
// by the inverse variance of its depth (triangulation angle, distance); the points that agree
// with the most projectors are averaged with those weights, a minority that disagrees is
// dropped, and a pixel where two disagreeing groups are equally many is left out. Across
// cameras, a point a lower-numbered camera already models (within overlap_tolerance_mm of that
// camera's point at the pixel it projects to) is left out of the later camera's mesh, so
// overlapping views are not doubled in the display surface.
#include <cstddef>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "render/mesh.hpp"
#include "vision/change_detection.hpp"
#include "vision/mesh.hpp"
#include "vision/simplify.hpp"

namespace procam::unit {

// One camera's decoded view of one projector (plane_scan.hpp gives them): CV_32F, NaN invalid.
// `row` may be empty for a columns-only code (then ray-plane triangulation is used).
struct CodeMaps {
  int camera = -1;
  int projector = -1;
  cv::Mat col, row;
};

struct SurfaceModelOptions {
  // Ray-ray: camera and projector rays further apart than this are a wrong decode.
  double max_ray_gap_mm = 4.0;
  double fuse_tolerance_mm = 6.0;
  // Fusion weights: each pair's point counts with the inverse variance of its depth, from the
  // triangulation angle and the projector's distance at that pixel (surface_model_fuse.hpp).
  // code_sigma_px: one sigma of a decoded coordinate (0.41 px measured at stripe centres).
  double code_sigma_px = 0.4;
  // Points agree within max(fuse_tolerance_mm, agree_sigmas x their difference's sigma).
  // Within that, the group with the most projectors wins; a pixel where two disagreeing groups
  // are equally many is left out: the office changed between their scans or one decode is
  // wrong, and depth cannot tell which.
  double agree_sigmas = 3.0;
  double overlap_tolerance_mm = 15.0;
  // The runtime mesh. The simplifier's bound holds on the raw points, so it must sit well above
  // the depth noise (up to 2.6 mm RMS on the far walls, docs/surface_model_runtime.md) to
  // remove the 80-90% of points the 1998 system did; 5 mm on a wall 3 m away moves a projected
  // pixel by well under one projector pixel for a viewer near the projector.
  // Curvature pass at 0.05, not the library's 0.01: depth noise of 2-2.6 mm over a 5x5 window
  // whose pixels are 5-6 mm apart gives a flat wall a surface variation of ~0.02, which would
  // mark every wall pixel a feature (and keep it); a 90-degree crease still scores ~0.1.
  vision::SimplifyOptions simplify{.epsilon_mm = 5.0, .curvature_threshold = 0.05};
  // Codes: one sigma 0.3 projector px (the library default) sits above the sub-pixel noise and
  // near stripe-centre quantisation (0.29 px RMS), so either decoding is judged fairly.
  vision::ChangeOptions change{};
};

// One finished, immutable display surface.
struct PublishedSurface {
  std::uint64_t version = 0;
  render::Mesh mesh;               // world frame (mm), what render::Renderer::setSurface takes
  vision::TriangleMesh triangles;  // the same vertices and faces (PLY export)
  std::vector<vision::SimplifyStats> per_camera;
};

struct PairChange {
  int camera = -1, projector = -1;
  vision::ChangeReport report;
  // The pair's device moved and was recalibrated before this pair's codes came (awaitingCodes):
  // these maps were taken whole, not compared (report left empty, kind kNone).
  bool renewed = false;
};

// What one update did.
struct ModelUpdate {
  std::vector<PairChange> pairs;
  std::vector<std::size_t> updated_pixels;  // per camera: fused pixels recomputed
  std::vector<cv::Rect> updated_box;        // per camera: their bounding box (empty: none)
  // Devices that moved (a projector: its codes drifted coherently, vision::ChangeKind::kDrift;
  // a camera: all its pairs changed while other cameras saw the same projectors still): the
  // office did not change, the device did. Their pairs are left as they were, for
  // autocalibration (autocalibration.hpp).
  std::vector<int> drifted_projectors, drifted_cameras;
  // Projectors whose every pair disagreed with the model over more than half the compared
  // pixels without one coherent drift: what a projector turned while its code set was being
  // shown gives (the set's first planes from the old pose, the rest from the new one). Such
  // codes are not taken over once: the projector's next set decides (a drift, or the same change
  // again, which is then taken). A real change that large is taken one set later.
  std::vector<int> held_projectors;
  std::uint64_t version = 0;  // of the surface published after it (unchanged: nothing changed)
};

class SurfaceModel {
 public:
  static std::expected<SurfaceModel, std::string> create(const UnitCalibration& calibration,
                                                         const SurfaceModelOptions& options = {});
  SurfaceModel(SurfaceModel&&) noexcept;
  SurfaceModel& operator=(SurfaceModel&&) noexcept;
  ~SurfaceModel();

  // The first full model from maps of any set of pairs (each pair at most once).
  std::expected<void, std::string> build(std::span<const CodeMaps> maps);
  // New maps of pairs already in the model: change detection per pair against the codes the
  // model holds, re-triangulation of the changed pixels only, re-fusion of those pixels,
  // re-meshing and publication when anything changed.
  std::expected<ModelUpdate, std::string> update(std::span<const CodeMaps> maps);
  // A device's new pose (autocalibration.hpp): its pairs' tables are rebuilt and their maps
  // replaced by `maps` (its current codes), fully re-triangulated, and the surface republished.
  // A pair of the device that `maps` lacks holds codes of the old pose, which the new pose
  // would triangulate wrong: it is left out of the model (awaitingCodes) until update() brings
  // its next set, which is then taken whole.
  std::expected<void, std::string> setProjectorPose(int projector,
                                                    const vision::Pose& world_to_device,
                                                    std::span<const CodeMaps> maps);
  std::expected<void, std::string> setCameraPose(int camera, const vision::Pose& world_to_device,
                                                 std::span<const CodeMaps> maps);

  // The latest published surface (null before build()). Safe to call from another thread.
  std::shared_ptr<const PublishedSurface> surface() const;
  // Fused points of one camera, CV_32FC3: world frame / that camera's frame (mm, NaN none).
  const cv::Mat& worldPoints(int camera) const;
  const cv::Mat& cameraPoints(int camera) const;
  // The reference codes the model holds for a pair (null when it has none). For a pair that is
  // awaitingCodes they are the old pose's codes (the pair is still in the model's scanning).
  const CodeMaps* maps(int camera, int projector) const;
  // True for a pair whose device was given a new pose without new codes of this pair.
  bool awaitingCodes(int camera, int projector) const;
  const UnitCalibration& calibration() const;
  const SurfaceModelOptions& options() const;

  // Binary PLY of the latest surface (world frame, mm).
  std::expected<void, std::string> writePly(const std::filesystem::path& path) const;

 private:
  struct Impl;
  explicit SurfaceModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Simplified camera-frame mesh -> the renderer's mesh in the world frame (normals computed).
render::Mesh toRenderMesh(const vision::TriangleMesh& world_mesh);

}  // namespace procam::unit
