#include "firmware_host/ground_truth/display_true_surface.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hw/sim/scene.hpp"

namespace procam::unit {
namespace {

using Xform = vision::Pose;  // object -> world

glm::vec3 toGlm(const cv::Vec3d& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// corner + s u + t v, s, t in [0, 1], as n x n cells.
void addQuad(render::Mesh& m, const Xform& x, const cv::Vec3d& corner, const cv::Vec3d& u,
             const cv::Vec3d& v, int n) {
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double s = static_cast<double>(i) / n, t = static_cast<double>(j) / n;
      m.positions.push_back(toGlm(x.apply(corner + s * u + t * v)));
    }
  const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j),
                                         at(i + 1, j + 1), at(i, j + 1)});
}

void addBox(render::Mesh& m, const Xform& x, const cv::Vec3d& lo, const cv::Vec3d& hi, int n) {
  const cv::Vec3d d = hi - lo;
  const cv::Vec3d ex(d[0], 0, 0), ey(0, d[1], 0), ez(0, 0, d[2]);
  addQuad(m, x, lo, ex, ey, n);       // bottom
  addQuad(m, x, lo + ez, ex, ey, n);  // top
  addQuad(m, x, lo, ex, ez, n);       // y = lo
  addQuad(m, x, lo + ey, ex, ez, n);  // y = hi
  addQuad(m, x, lo, ey, ez, n);       // x = lo
  addQuad(m, x, lo + ex, ey, ez, n);  // x = hi
}

void addCylinder(render::Mesh& m, const Xform& x, const cv::Vec3d& base, double r, double h,
                 int seg) {
  const auto first = static_cast<std::uint32_t>(m.positions.size());
  for (int k = 0; k < seg; ++k) {
    const double a = 2 * std::numbers::pi * k / seg;
    const cv::Vec3d rim = base + cv::Vec3d(r * std::cos(a), r * std::sin(a), 0);
    m.positions.push_back(toGlm(x.apply(rim)));
    m.positions.push_back(toGlm(x.apply(rim + cv::Vec3d(0, 0, h))));
  }
  const auto bottom = static_cast<std::uint32_t>(m.positions.size());
  m.positions.push_back(toGlm(x.apply(base)));
  m.positions.push_back(toGlm(x.apply(base + cv::Vec3d(0, 0, h))));
  for (int k = 0; k < seg; ++k) {
    const std::uint32_t a0 = first + 2 * static_cast<std::uint32_t>(k),
                        a1 = first + 2 * static_cast<std::uint32_t>((k + 1) % seg);
    m.indices.insert(m.indices.end(), {a0, a1, a1 + 1, a0, a1 + 1, a0 + 1});
    m.indices.insert(m.indices.end(), {bottom, a1, a0, bottom + 1, a0 + 1, a1 + 1});
  }
}

void addSphere(render::Mesh& m, const Xform& x, const cv::Vec3d& c, double r, int seg) {
  const int rings = std::max(seg / 2, 2);
  const auto first = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j <= rings; ++j) {
    const double th = std::numbers::pi * j / rings;
    for (int k = 0; k <= seg; ++k) {
      const double ph = 2 * std::numbers::pi * k / seg;
      m.positions.push_back(
          toGlm(x.apply(c + r * cv::Vec3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                          std::cos(th)))));
    }
  }
  const auto at = [&](int k, int j) {
    return first + static_cast<std::uint32_t>(j * (seg + 1) + k);
  };
  for (int j = 0; j < rings; ++j)
    for (int k = 0; k < seg; ++k)
      m.indices.insert(m.indices.end(), {at(k, j), at(k + 1, j), at(k + 1, j + 1), at(k, j),
                                         at(k + 1, j + 1), at(k, j + 1)});
}

}  // namespace

std::expected<render::Mesh, std::string> trueSurfaceMesh(const hw::sim::Installation& inst,
                                                         const TrueSurfaceOptions& o) {
  const int n = std::max(o.quad_subdivisions, 1), seg = std::max(o.round_segments, 3);
  render::Mesh m;
  const cv::Vec3d s = inst.room.size_mm;
  const Xform identity;
  // The room as a box seen from inside (faces are not culled, so winding does not matter).
  addBox(m, identity, {0, 0, 0}, s, n);
  for (const auto& obj : inst.objects) {
    if (!obj.path.waypoints.empty()) continue;
    if (obj.movable && !o.include_movable) continue;
    const Xform x = hw::sim::poseFromPlacement(obj.position_mm, obj.rotation_deg);
    for (const auto& part : obj.parts) {
      const auto& sh = part.shape;
      const std::string where =
          inst.source_file + ": object '" + obj.name + "' part '" + part.name + "': ";
      switch (sh.kind) {
        case hw::sim::ShapeKind::Quad:
          if (cv::norm(sh.b.cross(sh.c)) <= 0)
            return std::unexpected(where + "quad of zero area, expected two independent edges");
          addQuad(m, x, sh.a, sh.b, sh.c, n);
          break;
        case hw::sim::ShapeKind::Box:
          if (!(sh.b[0] > sh.a[0] && sh.b[1] > sh.a[1] && sh.b[2] > sh.a[2]))
            return std::unexpected(where + "box max not above min on every axis");
          addBox(m, x, sh.a, sh.b, n);
          break;
        case hw::sim::ShapeKind::Cylinder:
          if (!(sh.radius > 0 && sh.height > 0))
            return std::unexpected(where + "cylinder radius and height must be positive");
          addCylinder(m, x, sh.a, sh.radius, sh.height, seg);
          break;
        case hw::sim::ShapeKind::Sphere:
          if (!(sh.radius > 0)) return std::unexpected(where + "sphere radius must be positive");
          addSphere(m, x, sh.a, sh.radius, seg);
          break;
      }
    }
  }
  return m;
}

}  // namespace procam::unit
