#include "hw/sim/scene.hpp"

#include <algorithm>
#include <cmath>

#include <span>

#include <opencv2/imgcodecs.hpp>

#include "hw/sim/scene_shapes.hpp"
#include "vision/image_file.hpp"

namespace procam::hw::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

cv::Vec3d inverse(const cv::Vec3d& d) {
  // +-inf for axis-parallel rays: IEEE arithmetic handles the slab test.
  return {1.0 / d[0], 1.0 / d[1], 1.0 / d[2]};
}

cv::Matx33d rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
cv::Matx33d rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
cv::Matx33d rotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

Bounds localBounds(const ShapeSpec& s) {
  Bounds b;
  switch (s.kind) {
    case ShapeKind::Quad:
      b.add(s.a);
      b.add(s.a + s.b);
      b.add(s.a + s.c);
      b.add(s.a + s.b + s.c);
      break;
    case ShapeKind::Box:
      b.add(s.a);
      b.add(s.b);
      break;
    case ShapeKind::Cylinder:
      b.add(s.a - cv::Vec3d(s.radius, s.radius, 0));
      b.add(s.a + cv::Vec3d(s.radius, s.radius, s.height));
      break;
    case ShapeKind::Sphere:
      b.add(s.a - cv::Vec3d(s.radius, s.radius, s.radius));
      b.add(s.a + cv::Vec3d(s.radius, s.radius, s.radius));
      break;
  }
  // A quad is flat: pad so that the slab test never sees a zero-width box.
  b.lo -= cv::Vec3d(1, 1, 1);
  b.hi += cv::Vec3d(1, 1, 1);
  return b;
}

Bounds transformed(const Bounds& b, const vision::Pose& pose) {
  Bounds out;
  for (const auto& c : b.corners()) out.add(pose.apply(c));
  return out;
}

double srgbToLinear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

}  // namespace

vision::Pose poseFromPlacement(const cv::Vec3d& position_mm, const cv::Vec3d& rotation_deg) {
  vision::Pose p;
  p.R = rotZ(rotation_deg[2] * kDegToRad) * rotY(rotation_deg[1] * kDegToRad) *
        rotX(rotation_deg[0] * kDegToRad);
  p.T = position_mm;
  return p;
}

void Bounds::add(const cv::Vec3d& p) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::min(lo[a], p[a]);
    hi[a] = std::max(hi[a], p[a]);
  }
}

bool Bounds::hitBy(const Ray& ray, double t_max) const {
  return hitBy(ray.origin, inverse(ray.dir), t_max);
}

bool Bounds::hitBy(const cv::Vec3d& origin, const cv::Vec3d& inv_dir, double t_max) const {
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (lo[a] - origin[a]) * inv_dir[a], tb = (hi[a] - origin[a]) * inv_dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

std::array<cv::Vec3d, 8> Bounds::corners() const {
  std::array<cv::Vec3d, 8> c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<std::size_t>(i)] = {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1],
                                      (i & 4) ? hi[2] : lo[2]};
  return c;
}

double Texture::at(double s, double t) const {
  const int w = linear.cols, h = linear.rows;
  const double x = std::clamp(s * w - 0.5, 0.0, w - 1.0);
  const double y = std::clamp(t * h - 0.5, 0.0, h - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = linear.ptr<float>(y0);
  const float* r1 = linear.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

void Scene::addObject(Object o, const std::vector<std::string>& part_names) {
  for (std::size_t i = 0; i < o.parts.size(); ++i) {
    Primitive& p = o.parts[i];
    p.surface = static_cast<SurfaceId>(surface_names_.size());
    o.local_bounds.add(localBounds(p.shape).lo);
    o.local_bounds.add(localBounds(p.shape).hi);
    if (p.shape.kind == ShapeKind::Quad) {
      p.n = p.shape.b.cross(p.shape.c);
      p.n /= cv::norm(p.n);
    }
    surface_names_.push_back(o.name + "." + part_names[i]);
    surface_object_.push_back(static_cast<int>(objects_.size()));
  }
  o.to_local = o.to_world.inverse();
  o.bounds = transformed(o.local_bounds, o.to_world);
  objects_.push_back(std::move(o));
}

std::expected<Scene, std::string> Scene::fromInstallation(const Installation& inst) {
  Scene scene;
  // The room: six quads facing inwards (u x v points into the room).
  {
    const cv::Vec3d s = inst.room.size_mm;
    Object room;
    room.name = "room";
    std::vector<std::string> names;
    auto quad = [&](const char* name, cv::Vec3d corner, cv::Vec3d u, cv::Vec3d v, double albedo) {
      Primitive p;
      p.shape.kind = ShapeKind::Quad;
      p.shape.a = corner;
      p.shape.b = u;
      p.shape.c = v;
      p.albedo = albedo;
      room.parts.push_back(p);
      names.emplace_back(name);
    };
    quad("floor", {0, 0, 0}, {s[0], 0, 0}, {0, s[1], 0}, inst.room.floor_albedo);
    quad("ceiling", {0, 0, s[2]}, {0, s[1], 0}, {s[0], 0, 0}, inst.room.ceiling_albedo);
    quad("wall_south", {0, 0, s[2]}, {s[0], 0, 0}, {0, 0, -s[2]}, inst.room.wall_albedo);
    quad("wall_north", {s[0], s[1], s[2]}, {-s[0], 0, 0}, {0, 0, -s[2]}, inst.room.wall_albedo);
    quad("wall_west", {0, s[1], s[2]}, {0, -s[1], 0}, {0, 0, -s[2]}, inst.room.wall_albedo);
    quad("wall_east", {s[0], 0, s[2]}, {0, s[1], 0}, {0, 0, -s[2]}, inst.room.wall_albedo);
    scene.addObject(std::move(room), names);
  }
  if (inst.objects.size() + 1 > static_cast<std::size_t>(kMaxObjects))
    return std::unexpected(inst.source_file + ": objects: " + std::to_string(inst.objects.size()) +
                           " objects: expected at most " + std::to_string(kMaxObjects - 1) +
                           " (the room is one more)");
  for (const auto& spec : inst.objects) {
    Object o;
    std::vector<std::string> names;
    o.name = spec.name;
    o.movable = spec.movable;
    o.to_world = poseFromPlacement(spec.position_mm, spec.rotation_deg);
    for (const auto& part : spec.parts) {
      Primitive p;
      p.shape = part.shape;
      p.albedo = part.material.albedo;
      p.specular = part.material.specular;
      p.shininess = part.material.shininess;
      if (!part.material.texture.empty()) {
        auto read = vision::readImageFile(part.material.texture, cv::IMREAD_GRAYSCALE);
        if (!read)
          return std::unexpected(inst.source_file + ": object '" + spec.name + "' part '" +
                                 part.name + "': texture: " + read.error());
        const cv::Mat img = std::move(*read);
        if (img.empty())
          return std::unexpected(inst.source_file + ": object '" + spec.name + "' part '" +
                                 part.name + "': texture '" + part.material.texture +
                                 "': expected a PNG file OpenCV can read");
        Texture tex;
        img.convertTo(tex.linear, CV_32F, 1.0 / 255.0);
        for (int y = 0; y < tex.linear.rows; ++y)
          for (float& v : std::span(tex.linear.ptr<float>(y), tex.linear.cols))
            v = static_cast<float>(srgbToLinear(v));
        p.texture = static_cast<int>(scene.textures_.size());
        scene.textures_.push_back(std::move(tex));
      }
      o.parts.push_back(p);
      names.push_back(part.name);
    }
    scene.addObject(std::move(o), names);
  }
  return scene;
}

int Scene::objectIndex(const std::string& name) const {
  for (std::size_t i = 0; i < objects_.size(); ++i)
    if (objects_[i].name == name) return static_cast<int>(i);
  return -1;
}

SurfaceId Scene::surfaceId(const std::string& qualified_name) const {
  for (std::size_t i = 1; i < surface_names_.size(); ++i)
    if (surface_names_[i] == qualified_name) return static_cast<SurfaceId>(i);
  return kNoSurface;
}

void Scene::setObjectPose(int object, const vision::Pose& object_to_world) {
  Object& o = objects_[static_cast<std::size_t>(object)];
  o.to_world = object_to_world;
  o.to_local = object_to_world.inverse();
  o.bounds = transformed(o.local_bounds, o.to_world);
  ++version_;
}

bool Scene::castLocal(const Object& o, const Ray& local, double t_min, double t_max, double& t,
                      int& part, cv::Vec3d& normal, cv::Vec2d& uv) {
  bool found = false;
  for (std::size_t i = 0; i < o.parts.size(); ++i) {
    const Primitive& p = o.parts[i];
    const ShapeSpec& s = p.shape;
    double tt = 0;
    cv::Vec3d n;
    cv::Vec2d st{0, 0};
    bool hit = false;
    switch (s.kind) {
      case ShapeKind::Quad:
        hit = shapes::quad(local.origin, local.dir, s.a, p.n, s.b, s.c, t_min, t_max, tt, st);
        n = p.n;
        break;
      case ShapeKind::Box:
        hit = shapes::box(local.origin, local.dir, s.a, s.b, t_min, t_max, tt, n);
        break;
      case ShapeKind::Cylinder:
        hit =
            shapes::cylinder(local.origin, local.dir, s.a, s.radius, s.height, t_min, t_max, tt, n);
        break;
      case ShapeKind::Sphere:
        hit = shapes::sphere(local.origin, local.dir, s.a, s.radius, t_min, t_max, tt, n);
        break;
    }
    if (hit) {
      t_max = tt;
      t = tt;
      part = static_cast<int>(i);
      normal = n;
      uv = st;
      found = true;
    }
  }
  return found;
}

Scene::ObjectSet Scene::objects(Filter filter) const {
  ObjectSet set;
  for (std::size_t i = 0; i < objects_.size(); ++i)
    if (filter == Filter::All || (filter == Filter::Movable) == objects_[i].movable)
      set.bits |= std::uint64_t{1} << i;
  return set;
}

std::optional<Hit> Scene::cast(const Ray& ray, double t_min, double t_max, Filter filter) const {
  return cast(ray, t_min, t_max, objects(filter));
}

bool Scene::occluded(const Ray& ray, double t_min, double t_max, Filter filter) const {
  return occluded(ray, t_min, t_max, objects(filter));
}

std::optional<Hit> Scene::cast(const Ray& ray, double t_min, double t_max, ObjectSet set) const {
  const Object* best_obj = nullptr;
  int best_part = -1;
  double best_t = t_max;
  cv::Vec3d best_n;
  cv::Vec2d best_uv;
  const cv::Vec3d inv_dir = inverse(ray.dir);
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const Object& o = objects_[i];
    if (!set.has(static_cast<int>(i)) || !o.bounds.hitBy(ray.origin, inv_dir, best_t)) continue;
    // Rigid transforms keep lengths, so t is the same in both frames.
    const Ray local{o.to_local.apply(ray.origin), o.to_local.R * ray.dir};
    double t = 0;
    int part = -1;
    cv::Vec3d n;
    cv::Vec2d uv;
    if (castLocal(o, local, t_min, best_t, t, part, n, uv)) {
      best_t = t;
      best_obj = &o;
      best_part = part;
      best_n = n;
      best_uv = uv;
    }
  }
  if (!best_obj) return std::nullopt;
  const Primitive& p = best_obj->parts[static_cast<std::size_t>(best_part)];
  Hit h;
  h.t = best_t;
  h.point = ray.origin + best_t * ray.dir;
  h.normal = best_obj->to_world.R * best_n;
  if (h.normal.dot(ray.dir) > 0) h.normal = -h.normal;
  h.surface = p.surface;
  h.albedo = p.albedo;
  if (p.texture >= 0)
    h.albedo *= textures_[static_cast<std::size_t>(p.texture)].at(best_uv[0], best_uv[1]);
  h.specular = p.specular;
  h.shininess = p.shininess;
  return h;
}

bool Scene::occluded(const Ray& ray, double t_min, double t_max, ObjectSet set) const {
  const cv::Vec3d inv_dir = inverse(ray.dir);
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const Object& o = objects_[i];
    if (!set.has(static_cast<int>(i)) || !o.bounds.hitBy(ray.origin, inv_dir, t_max)) continue;
    const Ray local{o.to_local.apply(ray.origin), o.to_local.R * ray.dir};
    double t = 0;
    int part = -1;
    cv::Vec3d n;
    cv::Vec2d uv;
    if (castLocal(o, local, t_min, t_max, t, part, n, uv)) return true;
  }
  return false;
}

}  // namespace procam::hw::sim
