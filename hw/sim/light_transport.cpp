#include "hw/sim/light_transport.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hw/sim/camera_sensor.hpp"

namespace procam::hw::sim {
namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

// One frame's words and the slots of it the exposure overlapped (microseconds each).
struct FrameLight {
  const std::uint32_t* words = nullptr;  // nullptr: nothing shown yet (all mirrors off)
  std::vector<std::pair<int, float>> slots;
};

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  // One SplitMix64 finaliser round over the pair: distinct captures get unrelated streams.
  std::uint64_t z = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

Exposure exposureFor(const sched::TriggerEvent& event, sched::Nanos latency) {
  return {event.camera, event.fired + latency, event.exposure};
}

EyeView eyeLookingAt(const cv::Vec3d& position_mm, const cv::Vec3d& target_mm, cv::Size size,
                     double horizontal_fov_deg) {
  EyeView eye;
  const double f =
      0.5 * size.width / std::tan(0.5 * horizontal_fov_deg * 3.14159265358979323846 / 180.0);
  eye.model.K = cv::Matx33d(f, 0, (size.width - 1) * 0.5, 0, f, (size.height - 1) * 0.5, 0, 0, 1);
  eye.model.size = size;
  cv::Vec3d z = target_mm - position_mm;
  z /= cv::norm(z);
  cv::Vec3d x = z.cross(cv::Vec3d(0, 0, 1));
  if (cv::norm(x) < 1e-9) x = cv::Vec3d(1, 0, 0);  // looking straight up or down
  x /= cv::norm(x);
  const cv::Vec3d y = z.cross(x);
  eye.world_to_eye.R = cv::Matx33d(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  eye.world_to_eye.T = -(eye.world_to_eye.R * position_mm);
  return eye;
}

LightTransport::LightTransport(OfficeWorld& world, PlaneWordFn word) : world_(world) {
  for (int j = 0; j < world.projectorCount(); ++j)
    frames_.emplace_back(world.projector(j).model.size, word);
  caches_.resize(static_cast<std::size_t>(world.cameraCount()));
  last_recomputed_.assign(caches_.size(), 0);
}

std::expected<void, std::string> LightTransport::show(int projector, std::int64_t frame,
                                                      const cv::Mat& packed) {
  if (projector < 0 || projector >= world_.projectorCount())
    return std::unexpected("projector " + std::to_string(projector) + ": expected 0 to " +
                           std::to_string(world_.projectorCount() - 1));
  auto r = frames(projector).show(frame, packed);
  if (!r) return std::unexpected(world_.projector(projector).name + ": " + r.error());
  return {};
}

CameraCache& LightTransport::cache(int camera) {
  auto& c = caches_[static_cast<std::size_t>(camera)];
  // Built on first use: a test that uses one camera never pays for the other.
  if (!c) c = std::make_unique<CameraCache>(world_, camera);
  last_recomputed_[static_cast<std::size_t>(camera)] = c->update();
  return *c;
}

void LightTransport::prepare(int camera, sched::TimePoint t) {
  world_.setTime(t);
  cache(camera);
}

std::expected<void, std::string> LightTransport::check(const Exposure& e) const {
  if (e.camera < 0 || e.camera >= world_.cameraCount())
    return std::unexpected("exposure: camera " + std::to_string(e.camera) + ": expected 0 to " +
                           std::to_string(world_.cameraCount() - 1));
  if (e.duration.count() <= 0)
    return std::unexpected("exposure: duration " + std::to_string(e.duration.count()) +
                           " ns: expected a positive duration");
  return {};
}

void LightTransport::accumulate(const Exposure& e, const CameraLayer& layer, cv::Mat& out) {
  const CameraSpec& cam = world_.camera(e.camera);
  const std::size_t n = static_cast<std::size_t>(cam.model.size.area());
  const double exposure_us = static_cast<double>(e.duration.count()) * 1e-3;
  const auto overlaps = world_.clock().overlaps(e.start, e.start + e.duration);

  // Per projector, the planes each frame showed during the exposure.
  struct ProjectorLight {
    std::vector<FrameLight> frames;
    float base = 0, on = 0;  // every mirror leaks `base` when off; on adds `on` per lit us
  };
  std::vector<ProjectorLight> projectors(static_cast<std::size_t>(world_.projectorCount()));
  for (int j = 0; j < world_.projectorCount(); ++j) {
    ProjectorLight& pl = projectors[static_cast<std::size_t>(j)];
    for (std::size_t i = 0; i < overlaps.size(); ++i) {
      const SlotOverlap& o = overlaps[i];
      if (i == 0 || o.frame != overlaps[i - 1].frame) {
        const cv::Mat& words = frames(j).wordsFor(o.frame);
        pl.frames.push_back({words.empty() ? nullptr : words.ptr<std::uint32_t>(0), {}});
      }
      pl.frames.back().slots.emplace_back(
          o.slot, static_cast<float>(static_cast<double>(o.overlap.count()) * 1e-3));
    }
    const double leak = 1.0 / world_.projector(j).contrast;
    pl.base = static_cast<float>(leak * exposure_us);
    pl.on = static_cast<float>(1.0 - leak);
  }

  out.create(cam.model.size, CV_32FC1);
  auto* dst = out.ptr<float>(0);
  const auto ambient = static_cast<float>(world_.installation().ambient * exposure_us);
  const auto sensitivity = static_cast<float>(cam.sensor.sensitivity_e_per_us);
  // Pixels are independent: two cores read the look-ups of half the image each.
  constexpr int kChunk = 4096;
  const int chunks = static_cast<int>((n + kChunk - 1) / kChunk);
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& range) {
    const std::size_t p0 = static_cast<std::size_t>(range.start) * kChunk;
    const std::size_t p1 = std::min(n, static_cast<std::size_t>(range.end) * kChunk);
    for (std::size_t p = p0; p < p1; ++p) dst[p] = ambient * layer.albedo[p];
    for (std::size_t j = 0; j < projectors.size(); ++j) {
      const ProjectorLight& pl = projectors[j];
      const float* factor = layer.factor.data() + j * n;
      const std::int32_t* mirror = layer.proj_pixel.data() + j * n;
      for (std::size_t p = p0; p < p1; ++p) {
        const std::int32_t m = mirror[p];
        if (m < 0) continue;
        float lit = 0;
        for (const FrameLight& fl : pl.frames) {
          if (!fl.words) continue;
          const std::uint32_t w = fl.words[m];
          for (const auto& [slot, us] : fl.slots)
            if ((w >> slot) & 1u) lit += us;
        }
        dst[p] += factor[p] * (pl.base + pl.on * lit);
      }
    }
    for (std::size_t p = p0; p < p1; ++p) dst[p] *= sensitivity;
  });
}

std::expected<cv::Mat, std::string> LightTransport::signal(const Exposure& exposure) {
  if (auto ok = check(exposure); !ok) return std::unexpected(ok.error());
  world_.setTime(exposure.start + exposure.duration / 2);
  const CameraLayer& layer = cache(exposure.camera).current();
  cv::Mat out;
  accumulate(exposure, layer, out);
  return out;
}

std::expected<cv::Mat, std::string> LightTransport::capture(const Exposure& exposure) {
  auto electrons = signal(exposure);
  if (!electrons) return electrons;
  const std::uint64_t seed =
      mix(mix(world_.installation().seed, static_cast<std::uint64_t>(exposure.camera)),
          static_cast<std::uint64_t>(sched::toNanos(exposure.start)));
  return readOutSensor(world_.camera(exposure.camera).sensor, *electrons, seed);
}

cv::Mat LightTransport::trueDepth(int camera) {
  CameraCache& c = cache(camera);
  const CameraLayer& l = c.current();
  const vision::Pose& pose = world_.camera(camera).world_to_device;
  cv::Mat out(c.height(), c.width(), CV_32FC1);
  auto* d = out.ptr<float>(0);
  for (std::size_t p = 0; p < c.pixels(); ++p)
    d[p] = l.surface[p] == kNoSurface ? kNaNf
                                      : static_cast<float>(pose.apply(cv::Vec3d(l.point[p]))[2]);
  return out;
}

cv::Mat LightTransport::truePoints(int camera) {
  CameraCache& c = cache(camera);
  cv::Mat out(c.height(), c.width(), CV_32FC3);
  std::copy(c.current().point.begin(), c.current().point.end(), out.ptr<cv::Vec3f>(0));
  return out;
}

cv::Mat LightTransport::trueSurfaces(int camera) {
  CameraCache& c = cache(camera);
  cv::Mat out(c.height(), c.width(), CV_32SC1);
  std::copy(c.current().surface.begin(), c.current().surface.end(), out.ptr<std::int32_t>(0));
  return out;
}

cv::Mat LightTransport::trueProjectorPixels(int camera, int projector) {
  CameraCache& c = cache(camera);
  const CameraLayer& l = c.current();
  const ProjectorSpec& proj = world_.projector(projector);
  cv::Mat out(c.height(), c.width(), CV_32FC2, cv::Scalar(kNaNf, kNaNf));
  auto* d = out.ptr<cv::Vec2f>(0);
  const std::size_t base = static_cast<std::size_t>(projector) * c.pixels();
  for (std::size_t p = 0; p < c.pixels(); ++p) {
    if (l.proj_pixel[base + p] < 0) continue;
    const cv::Point2d px = projectToDevice(proj, cv::Vec3d(l.point[p]));
    d[p] = cv::Vec2f(static_cast<float>(px.x), static_cast<float>(px.y));
  }
  return out;
}

}  // namespace procam::hw::sim
