#pragma once
// How much of one projector's light a surface point sends toward a viewpoint (a camera or an
// eye), per unit of the projector pixel's drive: inverse-square distance, the cosine of the
// incidence angle, Lambertian albedo plus a Blinn-Phong highlight for glossy surfaces (Blinn
// 1977), and the shadow of everything between the point and the projector. Single bounce: light
// reflected off one surface onto another is left out.
#include <cmath>
#include <cstdint>

#include "hw/sim/office_world.hpp"
#include "hw/sim/scene.hpp"

namespace procam::hw::sim {

inline constexpr double kShadowOffsetMm = 0.5;

struct Contribution {
  float factor = 0;         // irradiance x reflectance toward the viewpoint (0: no light)
  std::int32_t pixel = -1;  // projector pixel index y * width + x (nearest mirror), -1: none
  bool shadowed = false;    // inside the projector's image and facing it, but blocked
};

// `view_dir`: unit vector from the point toward the viewpoint. `filter` selects the objects
// that may cast the shadow (a Scene::Filter or a Scene::ObjectSet).
template <typename ObjectFilter>
Contribution contributionAt(const Scene& scene, const ProjectorSpec& proj, const cv::Vec3d& point,
                            const cv::Vec3d& normal, double albedo, double specular,
                            double shininess, const cv::Vec3d& view_dir, ObjectFilter filter) {
  Contribution c;
  const cv::Point2d px = projectToDevice(proj, point);
  if (!std::isfinite(px.x)) return c;
  cv::Vec3d l = proj.position_mm - point;
  const double d = std::sqrt(l.dot(l));
  l /= d;
  const double cos_i = normal.dot(l);
  if (cos_i <= 0) return c;
  if (scene.occluded({point + kShadowOffsetMm * normal, l}, 0.0, d - 2 * kShadowOffsetMm, filter)) {
    c.shadowed = true;
    return c;
  }
  double reflect = albedo;
  if (specular > 0) {
    cv::Vec3d h = l + view_dir;
    const double hn = std::sqrt(h.dot(h));
    if (hn > 0) reflect += specular * std::pow(std::max(0.0, normal.dot(h) / hn), shininess);
  }
  const double r_m = d * 1e-3;
  c.factor = static_cast<float>(proj.brightness * cos_i / (r_m * r_m) * reflect);
  // Nearest mirror; projectToDevice keeps px in [-0.5, size - 0.5), so floor(px + 0.5) is inside.
  const int x = static_cast<int>(std::floor(px.x + 0.5)),
            y = static_cast<int>(std::floor(px.y + 0.5));
  c.pixel = y * proj.model.size.width + x;
  return c;
}

}  // namespace procam::hw::sim
