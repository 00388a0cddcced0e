#include "render/pinhole_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace procam::render {

glm::dmat4 toMat4(const vision::Pose& p) {
  glm::dmat4 m(1.0);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[c][r] = p.R(r, c);  // glm is column-major: m[column][row]
    m[3][r] = p.T[r];
  }
  return m;
}

glm::dmat4 PinholeView::clipFromDevice() const {
  // ndc_x = 2 (u + 0.5) / W - 1 with u = fx x/z + cx; likewise y with v (rows top first, see the
  // header). Depth: the usual perspective mapping of z in [near, far] to [-1, 1].
  const double W = width, H = height, n = near_z, f = far_z;
  glm::dmat4 m(0.0);
  m[0][0] = 2 * fx / W;
  m[2][0] = 2 * (cx + 0.5) / W - 1;
  m[1][1] = 2 * fy / H;
  m[2][1] = 2 * (cy + 0.5) / H - 1;
  m[2][2] = (f + n) / (f - n);
  m[3][2] = -2 * f * n / (f - n);
  m[2][3] = 1;
  return m;
}

glm::dmat4 PinholeView::clipFromWorld() const {
  return clipFromDevice() * world_to_device;
}

glm::dvec3 PinholeView::deviceOf(const glm::dvec3& world) const {
  return glm::dvec3(world_to_device * glm::dvec4(world, 1.0));
}

glm::dvec2 PinholeView::pixelOf(const glm::dvec3& world) const {
  const glm::dvec3 d = deviceOf(world);
  if (d.z <= 0) return glm::dvec2(std::numeric_limits<double>::quiet_NaN());
  return {fx * d.x / d.z + cx, fy * d.y / d.z + cy};
}

glm::dvec3 PinholeView::centreInWorld() const {
  return glm::dvec3(glm::inverse(world_to_device) * glm::dvec4(0, 0, 0, 1));
}

PinholeView pinholeFromModel(const vision::CameraModel& model, const vision::Pose& pose,
                             int margin_px) {
  PinholeView v;
  v.world_to_device = toMat4(pose);
  v.fx = model.fx();
  v.fy = model.fy();
  v.cx = model.cx() + margin_px;
  v.cy = model.cy() + margin_px;
  v.width = model.size.width + 2 * margin_px;
  v.height = model.size.height + 2 * margin_px;
  return v;
}

PinholeView lookAtView(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& down,
                       cv::Size size, double horizontal_fov_deg) {
  const glm::dvec3 z = glm::normalize(target - eye);
  const glm::dvec3 x = glm::normalize(glm::cross(down, z));  // right = down x forward
  const glm::dvec3 y = glm::cross(z, x);                     // down, orthogonal
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c) {
    m[c][0] = x[c];
    m[c][1] = y[c];
    m[c][2] = z[c];
  }
  m[3][0] = -glm::dot(x, eye);
  m[3][1] = -glm::dot(y, eye);
  m[3][2] = -glm::dot(z, eye);
  PinholeView v;
  v.world_to_device = m;
  v.width = size.width;
  v.height = size.height;
  v.fx = v.fy = 0.5 * size.width / std::tan(0.5 * horizontal_fov_deg * M_PI / 180.0);
  v.cx = 0.5 * (size.width - 1);
  v.cy = 0.5 * (size.height - 1);
  return v;
}

vision::Pose poseOf(const PinholeView& view) {
  vision::Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = view.world_to_device[c][r];
    p.T[r] = view.world_to_device[3][r];
  }
  return p;
}

void fitDepthRange(PinholeView& view, const std::vector<glm::dvec3>& world_points) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  bool behind = false;
  for (const auto& p : world_points) {
    const double z = view.deviceOf(p).z;
    if (z > 0) lo = std::min(lo, z);
    behind = behind || z <= 0;
    hi = std::max(hi, z);
  }
  if (hi <= 0) return;  // nothing in front: keep the current range
  view.far_z = hi * 1.02;
  // Points behind the device mean the enclosed surface may come arbitrarily close: fall back to a
  // near plane that still leaves 10 bits of depth precision over the range.
  const double floor_z = view.far_z / (behind ? 1000.0 : 10000.0);
  view.near_z = behind ? floor_z : std::max(lo * 0.98, floor_z);
}

}  // namespace procam::render
