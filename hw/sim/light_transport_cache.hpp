#pragma once
// What one camera sees of the office, cached: per pixel the visible surface point and, per
// projector, which mirror lights it and how strongly (zero in shadow). The geometry of a capture
// does not depend on what the projectors show, so a capture only has to look words up.
//
// Two layers: `static` holds the fixed objects and the movable ones at rest (still for the last
// kRestUpdates updates: the board once it is put down, a person who stands), computed again only
// when a device is knocked or an object starts or stops moving; `current` adds the moving objects
// where they are now. Each update redoes only the pixels a moving object can touch: those whose
// camera ray passes the object's bounding box (the box's projection is the hull of its corners'
// projections, in undistorted normalised coordinates), and, per projector, those whose static
// point falls inside the box's projection from that projector (the only points it can shadow).
// Pixels changed last time are restored from `static` first.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/office_world.hpp"

namespace procam::hw::sim {

struct CameraLayer {
  std::vector<SurfaceId> surface;  // kNoSurface where the ray leaves the scene
  std::vector<float> range;        // distance along the ray (mm), NaN none
  std::vector<cv::Vec3f> point;    // world (mm), NaN none
  std::vector<cv::Vec3f> normal;   // world, unit, facing the camera
  std::vector<float> albedo;       // reflectance of the ambient light
  // Per projector j, at [j * pixels + p]:
  std::vector<float> factor;             // light toward the camera per unit drive (0: none)
  std::vector<std::int32_t> proj_pixel;  // lighting mirror y * width + x, -1 none
  std::vector<std::uint8_t> shadowed;    // 1: in the image, facing, but blocked

  void resize(std::size_t pixels, std::size_t projectors);
  void copyPixel(const CameraLayer& from, std::size_t p, std::size_t pixels);
};

class CameraCache {
 public:
  CameraCache(const OfficeWorld& world, int camera);

  // Brings current() up to date with the world. Returns the number of pixels recomputed.
  std::size_t update();
  // Times the static layer was computed (the first time included).
  std::size_t rebuilds() const { return rebuilds_; }
  const CameraLayer& current() const { return current_; }
  int width() const { return w_; }
  int height() const { return h_; }
  std::size_t pixels() const { return n_; }

 private:
  void rebuildAll();
  void applyMovables();
  // Casts pixel p against `hit_filter`, lights it with shadows from `shadow_filter`.
  void evaluate(std::size_t p, Scene::ObjectSet hit_filter, Scene::ObjectSet shadow_filter,
                double t_max, CameraLayer& out) const;
  // Normalised-coordinate bounds of a box seen from a device; false when a corner is behind
  // it (then everything counts as inside).
  static bool boxInDevice(const Bounds& b, const DeviceSpec& d, cv::Rect2d& r);

  const OfficeWorld& world_;
  int camera_;
  int w_ = 0, h_ = 0;
  std::size_t n_ = 0, projectors_ = 0;
  cv::Vec3d centre_;
  std::vector<cv::Vec3f> dirs_;       // world ray direction per pixel (unit)
  std::vector<cv::Vec2f> cam_norm_;   // undistorted normalised coordinates per pixel
  std::vector<cv::Vec2f> proj_norm_;  // [j * n + p]: the static point seen from projector j
  // [d * tiles + t]: bounds of tile t's pixels in the camera (d = 0) and projector d - 1.
  std::vector<cv::Rect2f> tile_bounds_;
  CameraLayer static_, current_;
  std::vector<std::uint32_t> dirty_;  // pixels where current_ differs from static_
  std::vector<std::uint8_t> mark_;
  std::uint64_t scene_version_ = ~0ull, device_version_ = ~0ull;
  // Updates a movable object must stay still to join the static layer: one still update can be
  // a pause between two steps; a rebuild costs about as much as 20 updates of a walking person.
  static constexpr int kRestUpdates = 3;
  struct ObjectTrack {
    vision::Pose pose;
    bool seen = false;
    int still_updates = 0;
  };
  std::vector<ObjectTrack> objects_;  // per scene object (fixed ones unused)
  Scene::ObjectSet base_;             // the objects in static_
  std::size_t rebuilds_ = 0;
};

}  // namespace procam::hw::sim
