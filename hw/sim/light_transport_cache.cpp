#include "hw/sim/light_transport_cache.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hw/sim/light_contribution.hpp"

namespace procam::hw::sim {
namespace {

constexpr float kNoSample = std::numeric_limits<float>::quiet_NaN();

bool inside(const cv::Rect2d& r, const cv::Vec2f& n) {
  return n[0] >= r.x && n[1] >= r.y && n[0] <= r.x + r.width && n[1] <= r.y + r.height;
}

// Pixels per tile of the bounds below: a row and a half of a 640-wide camera.
constexpr std::size_t kTile = 1024;

// The normalised-coordinate bounds of `n` points (NaN ones skipped); width < 0 when none.
cv::Rect2f boundsOf(const cv::Vec2f* n, std::size_t count) {
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(n[i][0])) continue;
    x0 = std::min(x0, n[i][0]);
    x1 = std::max(x1, n[i][0]);
    y0 = std::min(y0, n[i][1]);
    y1 = std::max(y1, n[i][1]);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

bool overlaps(const cv::Rect2f& tile, const std::vector<cv::Rect2d>& rects) {
  if (tile.width < 0) return false;
  for (const auto& r : rects)
    if (tile.x <= r.x + r.width && r.x <= tile.x + tile.width && tile.y <= r.y + r.height &&
        r.y <= tile.y + tile.height)
      return true;
  return false;
}

bool samePose(const vision::Pose& a, const vision::Pose& b) {
  return a.R == b.R && a.T == b.T;
}

// Pixels are independent: the loops below run over chunks of them on every core, and each
// pixel's writes (its layer entries and its mark) come from one thread.
template <typename F>
void forPixelChunks(std::size_t n, F&& body) {
  constexpr std::size_t kChunk = 4096;
  const int chunks = static_cast<int>((n + kChunk - 1) / kChunk);
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& range) {
    body(static_cast<std::size_t>(range.start) * kChunk,
         std::min(n, static_cast<std::size_t>(range.end) * kChunk));
  });
}

}  // namespace

void CameraLayer::resize(std::size_t pixels, std::size_t projectors) {
  surface.assign(pixels, kNoSurface);
  range.assign(pixels, kNoSample);
  point.assign(pixels, cv::Vec3f(kNoSample, kNoSample, kNoSample));
  normal.assign(pixels, cv::Vec3f(0, 0, 0));
  albedo.assign(pixels, 0.f);
  factor.assign(pixels * projectors, 0.f);
  proj_pixel.assign(pixels * projectors, -1);
  shadowed.assign(pixels * projectors, 0);
}

void CameraLayer::copyPixel(const CameraLayer& from, std::size_t p, std::size_t pixels) {
  surface[p] = from.surface[p];
  range[p] = from.range[p];
  point[p] = from.point[p];
  normal[p] = from.normal[p];
  albedo[p] = from.albedo[p];
  for (std::size_t i = p; i < factor.size(); i += pixels) {
    factor[i] = from.factor[i];
    proj_pixel[i] = from.proj_pixel[i];
    shadowed[i] = from.shadowed[i];
  }
}

CameraCache::CameraCache(const OfficeWorld& world, int camera) : world_(world), camera_(camera) {
  const CameraSpec& c = world.camera(camera);
  w_ = c.model.size.width;
  h_ = c.model.size.height;
  n_ = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  projectors_ = static_cast<std::size_t>(world.projectorCount());
  objects_.resize(static_cast<std::size_t>(world.scene().objectCount()));
  // Undistorting a pixel takes Newton steps: once per camera, not per capture.
  cam_norm_.resize(n_);
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x) {
      const cv::Point2d n =
          c.model.pixelToNormalized({static_cast<double>(x), static_cast<double>(y)});
      cam_norm_[static_cast<std::size_t>(y * w_ + x)] =
          cv::Vec2f(static_cast<float>(n.x), static_cast<float>(n.y));
    }
}

bool CameraCache::boxInDevice(const Bounds& b, const DeviceSpec& d, cv::Rect2d& r) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& corner : b.corners()) {
    const cv::Vec3d X = d.world_to_device.apply(corner);
    if (X[2] < 1.0) return false;
    x0 = std::min(x0, X[0] / X[2]);
    x1 = std::max(x1, X[0] / X[2]);
    y0 = std::min(y0, X[1] / X[2]);
    y1 = std::max(y1, X[1] / X[2]);
  }
  r = {x0, y0, x1 - x0, y1 - y0};
  return true;
}

void CameraCache::evaluate(std::size_t p, Scene::ObjectSet hit_filter,
                           Scene::ObjectSet shadow_filter, double t_max, CameraLayer& out) const {
  const Scene& scene = world_.scene();
  const cv::Vec3d dir(dirs_[p]);
  const auto hit = scene.cast({centre_, dir}, 1e-3, t_max, hit_filter);
  if (!hit) return;
  out.surface[p] = hit->surface;
  out.range[p] = static_cast<float>(hit->t);
  out.point[p] = cv::Vec3f(hit->point);
  out.normal[p] = cv::Vec3f(hit->normal);
  out.albedo[p] = static_cast<float>(hit->albedo);
  for (std::size_t j = 0; j < projectors_; ++j) {
    const Contribution c =
        contributionAt(scene, world_.projector(static_cast<int>(j)), hit->point, hit->normal,
                       hit->albedo, hit->specular, hit->shininess, -dir, shadow_filter);
    const std::size_t i = j * n_ + p;
    out.factor[i] = c.factor;
    out.proj_pixel[i] = c.pixel;
    out.shadowed[i] = c.shadowed ? 1 : 0;
  }
}

void CameraCache::rebuildAll() {
  const CameraSpec& c = world_.camera(camera_);
  centre_ = c.position_mm;
  const cv::Matx33d Rt = c.world_to_device.R.t();
  dirs_.resize(n_);
  for (std::size_t p = 0; p < n_; ++p) {
    const cv::Vec3d d = Rt * cv::Vec3d(cam_norm_[p][0], cam_norm_[p][1], 1.0);
    dirs_[p] = cv::Vec3f(d / cv::norm(d));
  }
  static_.resize(n_, projectors_);
  forPixelChunks(n_, [&](std::size_t p0, std::size_t p1) {
    for (std::size_t p = p0; p < p1; ++p) evaluate(p, base_, base_, 1e300, static_);
  });
  proj_norm_.assign(n_ * projectors_, cv::Vec2f(kNoSample, kNoSample));
  for (std::size_t j = 0; j < projectors_; ++j) {
    const vision::Pose& pose = world_.projector(static_cast<int>(j)).world_to_device;
    for (std::size_t p = 0; p < n_; ++p) {
      if (static_.factor[j * n_ + p] <= 0) continue;  // unlit: a shadow cannot darken it more
      const cv::Vec3d X = pose.apply(cv::Vec3d(static_.point[p]));
      proj_norm_[j * n_ + p] =
          cv::Vec2f(static_cast<float>(X[0] / X[2]), static_cast<float>(X[1] / X[2]));
    }
  }
  // Per tile of pixels, where its points lie in each device: a moving object's box skips the
  // tiles it cannot touch without testing their pixels.
  const std::size_t tiles = (n_ + kTile - 1) / kTile;
  tile_bounds_.assign((projectors_ + 1) * tiles, cv::Rect2f());
  for (std::size_t t = 0; t < tiles; ++t) {
    const std::size_t p0 = t * kTile, count = std::min(n_, p0 + kTile) - p0;
    tile_bounds_[t] = boundsOf(cam_norm_.data() + p0, count);
    for (std::size_t j = 0; j < projectors_; ++j)
      tile_bounds_[(j + 1) * tiles + t] = boundsOf(proj_norm_.data() + j * n_ + p0, count);
  }
  current_ = static_;
  dirty_.clear();
  mark_.assign(n_, 0);
}

void CameraCache::applyMovables() {
  const Scene& scene = world_.scene();
  const Scene::ObjectSet all = scene.objects(Scene::Filter::All);
  const Scene::ObjectSet moving{all.bits & ~base_.bits};
  forPixelChunks(dirty_.size(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      current_.copyPixel(static_, dirty_[i], n_);
      mark_[dirty_[i]] = 0;
    }
  });
  dirty_.clear();
  if (moving.bits == 0) return;  // everything rests: the static layer is the whole picture

  std::vector<cv::Rect2d> rects;
  bool everywhere = false;
  auto collect = [&](const DeviceSpec& device) {
    rects.clear();
    everywhere = false;
    for (int o = 0; o < scene.objectCount(); ++o) {
      if (!moving.has(o)) continue;
      cv::Rect2d r;
      if (boxInDevice(scene.objectBounds(o), device, r))
        rects.push_back(r);
      else
        everywhere = true;
    }
  };
  auto inRects = [&](const cv::Vec2f& n) {
    bool in = everywhere;
    for (std::size_t r = 0; r < rects.size() && !in; ++r) in = inside(rects[r], n);
    return in;
  };

  // Rays the movable objects may now intercept.
  collect(world_.camera(camera_));
  std::vector<std::uint8_t> on_movable(n_, 0);
  const std::size_t tiles = (n_ + kTile - 1) / kTile;
  // The pixels of the tiles in [p0, p1) whose bounds in device `d` (0 camera, j + 1 projector j)
  // meet a box.
  auto forCandidates = [&](std::size_t d, std::size_t p0, std::size_t p1, auto&& pixel) {
    for (std::size_t t = p0 / kTile; t * kTile < p1; ++t) {
      if (!everywhere && !overlaps(tile_bounds_[d * tiles + t], rects)) continue;
      const std::size_t end = std::min(p1, (t + 1) * kTile);
      for (std::size_t p = std::max(p0, t * kTile); p < end; ++p) pixel(p);
    }
  };
  forPixelChunks(n_, [&](std::size_t p0, std::size_t p1) {
    forCandidates(0, p0, p1, [&](std::size_t p) {
      if (!inRects(cam_norm_[p])) return;
      const double t_static = std::isfinite(static_.range[p]) ? static_.range[p] : 1e300;
      const auto hit = scene.cast({centre_, cv::Vec3d(dirs_[p])}, 1e-3, t_static, moving);
      if (!hit) return;
      // A moving surface in front: everything about this pixel is new, its shadows from all.
      evaluate(p, all, all, t_static + 1.0, current_);
      on_movable[p] = 1;
      mark_[p] = 1;
    });
  });
  // Static points the movable objects may now shadow.
  for (std::size_t j = 0; j < projectors_; ++j) {
    const ProjectorSpec& proj = world_.projector(static_cast<int>(j));
    collect(proj);
    if (rects.empty() && !everywhere) continue;
    forPixelChunks(n_, [&](std::size_t p0, std::size_t p1) {
      forCandidates(j + 1, p0, p1, [&](std::size_t p) {
        const std::size_t i = j * n_ + p;
        if (on_movable[p] || static_.factor[i] <= 0 || !inRects(proj_norm_[i])) return;
        const cv::Vec3d P(static_.point[p]), n(static_.normal[p]);
        cv::Vec3d l = proj.position_mm - P;
        const double d = cv::norm(l);
        l /= d;
        if (scene.occluded({P + kShadowOffsetMm * n, l}, 0.0, d - 2 * kShadowOffsetMm, moving)) {
          current_.factor[i] = 0;
          current_.proj_pixel[i] = -1;
          current_.shadowed[i] = 1;
          mark_[p] = 1;
        }
      });
    });
  }
  for (std::size_t p = 0; p < n_; ++p)
    if (mark_[p]) dirty_.push_back(static_cast<std::uint32_t>(p));
}

std::size_t CameraCache::update() {
  const Scene& scene = world_.scene();
  const bool devices_changed = device_version_ != world_.deviceVersion();
  if (!devices_changed && scene_version_ == world_.sceneVersion()) return 0;
  // Which movable objects moved since the last update; those still for kRestUpdates updates
  // belong in the static layer (the board once it is put down), the others are redone each time.
  Scene::ObjectSet base = scene.objects(Scene::Filter::Fixed);
  for (int o = 0; o < scene.objectCount(); ++o) {
    if (!scene.movable(o)) continue;
    auto& track = objects_[static_cast<std::size_t>(o)];
    const bool moved = !track.seen || !samePose(track.pose, scene.objectPose(o));
    track.pose = scene.objectPose(o);
    track.seen = true;
    track.still_updates = moved ? 0 : track.still_updates + 1;
    if (track.still_updates >= kRestUpdates) base.bits |= std::uint64_t{1} << o;
  }
  scene_version_ = world_.sceneVersion();
  if (devices_changed || base.bits != base_.bits) {
    base_ = base;
    device_version_ = world_.deviceVersion();
    rebuildAll();
    ++rebuilds_;
  }
  applyMovables();
  return dirty_.size();
}

}  // namespace procam::hw::sim
