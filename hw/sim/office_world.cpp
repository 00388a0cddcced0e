#include "hw/sim/office_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace procam::hw::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kShadowEps = 0.5;  // mm: lifts shadow rays off their own surface

// The normalised bounds of the image border, sampled along the edges (corners alone miss a
// pincushion's bulge), widened by 5 % so the border pixels are never refused.
cv::Rect2d deviceField(const vision::CameraModel& m) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  const double w = m.size.width - 0.5, h = m.size.height - 0.5;
  for (int i = 0; i <= 16; ++i) {
    const double f = i / 16.0;
    for (cv::Point2d px :
         {cv::Point2d(-0.5 + f * (w + 0.5), -0.5), cv::Point2d(-0.5 + f * (w + 0.5), h),
          cv::Point2d(-0.5, -0.5 + f * (h + 0.5)), cv::Point2d(w, -0.5 + f * (h + 0.5))}) {
      const cv::Point2d n = m.pixelToNormalized(px);
      if (!std::isfinite(n.x) || !std::isfinite(n.y)) continue;
      x0 = std::min(x0, n.x);
      x1 = std::max(x1, n.x);
      y0 = std::min(y0, n.y);
      y1 = std::max(y1, n.y);
    }
  }
  if (x0 > x1) return {-1, -1, 2, 2};
  const double mx = 0.05 * (x1 - x0), my = 0.05 * (y1 - y0);
  return {x0 - mx, y0 - my, x1 - x0 + 2 * mx, y1 - y0 + 2 * my};
}

cv::Vec3d centreOf(const vision::Pose& world_to_device) {
  return world_to_device.centreOfTarget();
}

}  // namespace

cv::Point2d projectToDevice(const DeviceSpec& device, const cv::Vec3d& world_point) {
  const cv::Vec3d X = device.world_to_device.apply(world_point);
  if (!(X[2] > 0)) return {kNaN, kNaN};
  const cv::Point2d n(X[0] / X[2], X[1] / X[2]);
  const cv::Rect2d& f = device.field;
  if (n.x < f.x || n.y < f.y || n.x > f.x + f.width || n.y > f.y + f.height) return {kNaN, kNaN};
  const cv::Point2d px = device.model.normalizedToPixel(n);
  if (px.x < -0.5 || px.y < -0.5 || px.x >= device.model.size.width - 0.5 ||
      px.y >= device.model.size.height - 0.5)
    return {kNaN, kNaN};
  return px;
}

vision::Pose poseOnPath(const PathSpec& path, double t_s, const vision::Pose& placement) {
  const auto& w = path.waypoints;
  if (w.empty()) return placement;
  double t = t_s;
  if (path.loop && w.back().t_s > 0) {
    t = std::fmod(t_s, w.back().t_s);
    if (t < 0) t += w.back().t_s;
  }
  std::size_t i = 0;
  while (i + 1 < w.size() && w[i + 1].t_s <= t) ++i;
  cv::Vec3d pos = w[i].position_mm;
  double heading = w[i].heading_deg;
  if (i + 1 < w.size() && t > w[i].t_s) {
    const double a = (t - w[i].t_s) / (w[i + 1].t_s - w[i].t_s);
    pos = (1 - a) * w[i].position_mm + a * w[i + 1].position_mm;
    heading = (1 - a) * w[i].heading_deg + a * w[i + 1].heading_deg;
  }
  // The object's own rotation first (its tilt), then the heading, then the walk.
  vision::Pose p = placement;
  const vision::Pose walk = poseFromPlacement(pos, {0, 0, heading});
  p.R = walk.R * placement.R;
  p.T = pos;
  return p;
}

OfficeWorld::OfficeWorld(Installation inst, Scene scene)
    : inst_(std::move(inst)),
      scene_(std::move(scene)),
      clock_(inst_.clock),
      walks_(inst_.objects.size()) {}

std::expected<std::unique_ptr<OfficeWorld>, std::string> OfficeWorld::create(Installation inst) {
  for (auto& p : inst.projectors) p.field = deviceField(p.model);
  for (auto& c : inst.cameras) c.field = deviceField(c.model);
  auto scene = Scene::fromInstallation(inst);
  if (!scene) return std::unexpected(scene.error());
  std::unique_ptr<OfficeWorld> w(new OfficeWorld(std::move(inst), std::move(*scene)));
  w->applyPaths(0.0);
  return w;
}

int OfficeWorld::projectorIndex(const std::string& name) const {
  for (std::size_t i = 0; i < inst_.projectors.size(); ++i)
    if (inst_.projectors[i].name == name) return static_cast<int>(i);
  return -1;
}

int OfficeWorld::cameraIndex(const std::string& name) const {
  for (std::size_t i = 0; i < inst_.cameras.size(); ++i)
    if (inst_.cameras[i].name == name) return static_cast<int>(i);
  return -1;
}

vision::ProCamRig OfficeWorld::trueRig(int camera_index, int projector_index) const {
  vision::ProCamRig rig;
  rig.camera = camera(camera_index).model;
  rig.projector = projector(projector_index).model;
  rig.cam_to_proj = camera(camera_index)
                        .world_to_device.inverse()
                        .then(projector(projector_index).world_to_device);
  return rig;
}

void OfficeWorld::applyPaths(double t_s) {
  for (std::size_t i = 0; i < inst_.objects.size(); ++i) {
    const ObjectSpec& o = inst_.objects[i];
    if (o.path.waypoints.empty() || walks_[i].held) continue;
    const int idx = scene_.objectIndex(o.name);
    scene_.setObjectPose(idx, poseOnPath(o.path, t_s - walks_[i].lag_s,
                                         poseFromPlacement({0, 0, 0}, o.rotation_deg)));
  }
}

void OfficeWorld::setTime(sched::TimePoint t) {
  time_ = t;
  const auto step_ns = static_cast<std::int64_t>(std::llround(inst_.motion_step_us * 1000.0));
  const std::int64_t ns = sched::toNanos(t);
  // floor division (times before 0 are allowed)
  const std::int64_t step = ns >= 0 ? ns / step_ns : -((-ns + step_ns - 1) / step_ns);
  if (step == motion_step_index_) return;
  motion_step_index_ = step;
  applyPaths(static_cast<double>(step * step_ns) * 1e-9);
}

double OfficeWorld::stepTime() const {
  const auto step_ns = static_cast<std::int64_t>(std::llround(inst_.motion_step_us * 1000.0));
  return static_cast<double>(motion_step_index_ * step_ns) * 1e-9;
}

std::expected<void, std::string> OfficeWorld::setWalking(const std::string& name, bool walking) {
  for (std::size_t i = 0; i < inst_.objects.size(); ++i) {
    if (inst_.objects[i].name != name) continue;
    if (inst_.objects[i].path.waypoints.empty())
      return std::unexpected("object '" + name + "': has no path in " + inst_.source_file +
                             ": expected a walking object");
    Walk& w = walks_[i];
    if (walking == !w.held) return {};
    if (!walking) {
      w.held = true;
      w.held_at_s = stepTime();
      return {};
    }
    w.held = false;
    w.lag_s += stepTime() - w.held_at_s;
    applyPaths(stepTime());  // the pose it stood in, and from there on
    return {};
  }
  return std::unexpected("object '" + name + "': no such object in " + inst_.source_file);
}

std::expected<void, std::string> OfficeWorld::moveObject(const std::string& name,
                                                         const vision::Pose& object_to_world) {
  const int idx = scene_.objectIndex(name);
  if (idx < 0)
    return std::unexpected("object '" + name + "': no such object in " + inst_.source_file);
  if (!scene_.movable(idx))
    return std::unexpected("object '" + name + "': fixed: expected an object with 'movable: true'");
  scene_.setObjectPose(idx, object_to_world);
  return {};
}

void OfficeWorld::setProjectorPose(int i, const vision::Pose& world_to_device) {
  auto& p = inst_.projectors[static_cast<std::size_t>(i)];
  p.world_to_device = world_to_device;
  p.position_mm = centreOf(world_to_device);
  ++device_version_;
}

void OfficeWorld::setCameraPose(int i, const vision::Pose& world_to_device) {
  auto& c = inst_.cameras[static_cast<std::size_t>(i)];
  c.world_to_device = world_to_device;
  c.position_mm = centreOf(world_to_device);
  ++device_version_;
}

std::optional<cv::Vec3d> OfficeWorld::viewerEye(sched::TimePoint t) const {
  if (inst_.viewer.waypoints.empty()) return std::nullopt;
  return poseOnPath(inst_.viewer, static_cast<double>(sched::toNanos(t)) * 1e-9, {}).T;
}

std::optional<cv::Point2d> OfficeWorld::projectorPixelAt(int projector_index,
                                                         const cv::Vec3d& world_point,
                                                         bool check_shadow) const {
  const ProjectorSpec& p = projector(projector_index);
  const cv::Point2d px = projectToDevice(p, world_point);
  if (!std::isfinite(px.x)) return std::nullopt;
  if (check_shadow) {
    const cv::Vec3d to = p.position_mm - world_point;
    const double d = cv::norm(to);
    if (scene_.occluded({world_point, to / d}, kShadowEps, d - kShadowEps)) return std::nullopt;
  }
  return px;
}

}  // namespace procam::hw::sim
