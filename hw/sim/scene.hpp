#pragma once
// The office as ray-castable geometry: rigid objects, each a group of primitives (quads, boxes,
// capped cylinders, spheres) with a material, placed in the world by a pose that can change (the
// walking person, the board moved on the desk). Per ray: the nearest hit, its surface, normal and
// albedo (with the texture looked up). Brute force over objects with a bounding box each: an
// office has a few dozen primitives, so a hierarchy would cost more than it saves.
#include <array>
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/installation.hpp"
#include "vision/camera_model.hpp"

namespace procam::hw::sim {

// Surface ids start at 1; 0 means "nothing was hit".
using SurfaceId = std::int32_t;
inline constexpr SurfaceId kNoSurface = 0;

struct Ray {
  cv::Vec3d origin;
  cv::Vec3d dir;  // unit length: hit distances are in mm
};

struct Hit {
  double t = 0;      // distance along the ray
  cv::Vec3d point;   // world
  cv::Vec3d normal;  // world, unit, facing the ray's origin
  SurfaceId surface = kNoSurface;
  double albedo = 0;  // the material's albedo times its texture at the hit
  double specular = 0, shininess = 1;
};

// An axis-aligned box in the world.
struct Bounds {
  cv::Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const cv::Vec3d& p);
  bool empty() const { return lo[0] > hi[0]; }
  // Whether the ray crosses the box before `t_max`.
  bool hitBy(const Ray& ray, double t_max) const;
  // The same with the ray's per-axis 1 / dir worked out once (+-inf on an axis it parallels):
  // scene casts test every object's box with one ray, and the divisions were their largest cost.
  bool hitBy(const cv::Vec3d& origin, const cv::Vec3d& inv_dir, double t_max) const;
  std::array<cv::Vec3d, 8> corners() const;
};

struct Texture {
  cv::Mat linear;  // CV_32F, reflectance factor 0..1 (sRGB decoded)
  // Bilinear lookup at (s, t) in [0, 1]^2: s along the columns, t down the rows.
  double at(double s, double t) const;
};

class Scene {
 public:
  // Builds the room and the objects; textures are read here (the parser has checked they exist).
  static std::expected<Scene, std::string> fromInstallation(const Installation& inst);

  int objectCount() const { return static_cast<int>(objects_.size()); }
  int objectIndex(const std::string& name) const;  // -1 when absent
  const std::string& objectName(int object) const { return objects_[object].name; }
  bool movable(int object) const { return objects_[object].movable; }
  // object -> world. Changing it bumps version().
  const vision::Pose& objectPose(int object) const { return objects_[object].to_world; }
  void setObjectPose(int object, const vision::Pose& object_to_world);
  const Bounds& objectBounds(int object) const { return objects_[object].bounds; }
  std::uint64_t version() const { return version_; }

  // "object.part" for every surface id (index 0: "none").
  const std::string& surfaceName(SurfaceId id) const { return surface_names_[id]; }
  SurfaceId surfaceId(const std::string& qualified_name) const;  // kNoSurface when absent
  int surfaceCount() const { return static_cast<int>(surface_names_.size()) - 1; }
  int objectOfSurface(SurfaceId id) const { return surface_object_[id]; }

  // Which objects a query considers: by kind, or any set of them (bit i: object i; a scene has
  // at most kMaxObjects).
  enum class Filter { All, Fixed, Movable };
  struct ObjectSet {
    std::uint64_t bits = 0;
    bool has(int object) const { return (bits >> object) & 1u; }
  };
  static constexpr int kMaxObjects = 64;
  ObjectSet objects(Filter filter) const;
  // The nearest hit with t in (t_min, t_max); nullopt when none.
  std::optional<Hit> cast(const Ray& ray, double t_min = 1e-3, double t_max = 1e300,
                          Filter filter = Filter::All) const;
  std::optional<Hit> cast(const Ray& ray, double t_min, double t_max, ObjectSet set) const;
  // Whether anything lies on the ray strictly between t_min and t_max (shadow rays).
  bool occluded(const Ray& ray, double t_min, double t_max, Filter filter = Filter::All) const;
  bool occluded(const Ray& ray, double t_min, double t_max, ObjectSet set) const;

 private:
  struct Primitive {
    ShapeSpec shape;
    SurfaceId surface = kNoSurface;
    double albedo = 0.5, specular = 0, shininess = 20;
    int texture = -1;
    cv::Vec3d n;  // quads: unit normal u x v
  };
  struct Object {
    std::string name;
    bool movable = false;
    vision::Pose to_world, to_local;
    std::vector<Primitive> parts;
    Bounds local_bounds, bounds;
  };
  // Nearest hit of `ray` (in the object's frame) among its parts; fills t, local point/normal,
  // part.
  static bool castLocal(const Object& o, const Ray& local, double t_min, double t_max, double& t,
                        int& part, cv::Vec3d& normal, cv::Vec2d& uv);
  void addObject(Object o, const std::vector<std::string>& part_names);

  std::vector<Object> objects_;
  std::vector<Texture> textures_;
  std::vector<std::string> surface_names_{"none"};
  std::vector<int> surface_object_{-1};
  std::uint64_t version_ = 0;
};

// object -> world from a position and x-then-y-then-z rotation in degrees.
vision::Pose poseFromPlacement(const cv::Vec3d& position_mm, const cv::Vec3d& rotation_deg);

}  // namespace procam::hw::sim
