// The objects of an installation file: each a named rigid group of primitives with a material,
// placed by a position and rotation, optionally walking along a path of waypoints.
#include <cmath>
#include <filesystem>

#include "hw/sim/installation_sections.hpp"

namespace procam::hw::sim::detail {
namespace {

constexpr double kMaxObjectCoord = 100000;
constexpr double kMaxSize = 100000;

void readShape(MapReader& part, const std::string& key, ShapeKind kind, ShapeSpec& s) {
  auto shape = section(part, key);
  if (!shape) return;
  s.kind = kind;
  switch (kind) {
    case ShapeKind::Quad: {
      readVec3(*shape, "corner_mm", s.a, -kMaxObjectCoord, kMaxObjectCoord, true);
      const bool u = readVec3(*shape, "u_mm", s.b, -kMaxSize, kMaxSize, true);
      const bool v = readVec3(*shape, "v_mm", s.c, -kMaxSize, kMaxSize, true);
      // Zero-area quads have no normal: a typo rather than a surface.
      if (u && v && cv::norm(s.b.cross(s.c)) < 1e-6 * (1 + cv::norm(s.b) * cv::norm(s.c)))
        shape->reject("v_mm", "an edge not parallel to u_mm (the quad needs an area)");
      break;
    }
    case ShapeKind::Box: {
      const bool lo = readVec3(*shape, "min_mm", s.a, -kMaxObjectCoord, kMaxObjectCoord, true);
      const bool hi = readVec3(*shape, "max_mm", s.b, -kMaxObjectCoord, kMaxObjectCoord, true);
      if (lo && hi && !(s.b[0] > s.a[0] && s.b[1] > s.a[1] && s.b[2] > s.a[2]))
        shape->reject("max_mm", "each coordinate above min_mm's");
      break;
    }
    case ShapeKind::Cylinder:
      readVec3(*shape, "base_mm", s.a, -kMaxObjectCoord, kMaxObjectCoord, true);
      shape->number("radius_mm", s.radius, 0.1, kMaxSize, true);
      shape->number("height_mm", s.height, 0.1, kMaxSize, true);
      break;
    case ShapeKind::Sphere:
      readVec3(*shape, "centre_mm", s.a, -kMaxObjectCoord, kMaxObjectCoord, true);
      shape->number("radius_mm", s.radius, 0.1, kMaxSize, true);
      break;
  }
  shape->finish();
}

void readPart(MapReader& m, const std::string& base_dir, PartSpec& p) {
  if (m.string("name", p.name, kNameExpected, true) && !isName(p.name))
    m.reject("name", kNameExpected);
  static const std::pair<const char*, ShapeKind> kShapes[] = {{"quad", ShapeKind::Quad},
                                                              {"box", ShapeKind::Box},
                                                              {"cylinder", ShapeKind::Cylinder},
                                                              {"sphere", ShapeKind::Sphere}};
  int given = 0;
  std::string first;
  for (const auto& [key, kind] : kShapes)
    if (m.has(key)) {
      ++given;
      if (given == 1) {
        first = key;
        readShape(m, key, kind, p.shape);
      } else {
        m.reject(key, "one shape a part ('" + first + "' is already given)");
      }
    }
  for (const auto& [key, kind] : kShapes) m.find(key);  // known keys, even when absent
  if (given == 0) {
    const std::string path = m.keyPath("");
    m.diagnostics().add(m.mark(), "key '" + path.substr(0, path.size() - 1) + "'", "no shape",
                        "one of quad, box, cylinder or sphere");
  }
  m.number("albedo", p.material.albedo, 0, 1);
  m.number("specular", p.material.specular, 0, 10);
  m.number("shininess", p.material.shininess, 1, 10000);
  std::string texture;
  if (m.string("texture", texture, "a PNG file beside the installation file")) {
    const std::filesystem::path full = resolveIn(base_dir, texture);
    std::error_code ec;
    if (given == 1 && p.shape.kind != ShapeKind::Quad)
      m.reject("texture", "no texture: only quads carry one");
    else if (!std::filesystem::is_regular_file(full, ec))
      m.reject("texture", "a readable PNG file (" + full.string() + " is not a file)");
    else
      p.material.texture = full.string();
  }
  m.finish();
}

}  // namespace

void readPath(MapReader& m, PathSpec& p) {
  m.boolean("loop", p.loop);
  forEachItem(m, "waypoints", true, 2, 4096, "a list of 2 to 4096 waypoints", [&](MapReader& w) {
    Waypoint wp;
    const bool has_t = w.number("t_s", wp.t_s, 0, 1e7, true);
    readVec3(w, "position_mm", wp.position_mm, -kMaxObjectCoord, kMaxObjectCoord, true);
    w.number("heading_deg", wp.heading_deg, -3600, 3600);
    if (has_t && !p.waypoints.empty() && !(wp.t_s > p.waypoints.back().t_s))
      w.reject("t_s", "a time after the previous waypoint's (" +
                          formatNumber(p.waypoints.back().t_s) + " s)");
    w.finish();
    p.waypoints.push_back(wp);
  });
  m.finish();
}

void readObject(MapReader& m, const std::string& base_dir, ObjectSpec& o) {
  if (m.string("name", o.name, kNameExpected, true) && !isName(o.name))
    m.reject("name", kNameExpected);
  readVec3(m, "position_mm", o.position_mm, -kMaxObjectCoord, kMaxObjectCoord, false);
  readVec3(m, "rotation_deg", o.rotation_deg, -360, 360, false);
  m.boolean("movable", o.movable);
  if (auto path = section(m, "path")) {
    readPath(*path, o.path);
    o.movable = true;
  }
  std::vector<std::string> names;
  forEachItem(m, "parts", true, 1, 256, "a list of 1 to 256 parts", [&](MapReader& r) {
    PartSpec p;
    readPart(r, base_dir, p);
    for (const auto& n : names)
      if (n == p.name && !n.empty()) r.reject("name", "a part name unique within the object");
    names.push_back(p.name);
    o.parts.push_back(std::move(p));
  });
  m.finish();
}

}  // namespace procam::hw::sim::detail
