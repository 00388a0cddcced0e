#include "firmware_host/ground_truth/display_eye_cache.hpp"

#include "hw/sim/light_contribution.hpp"

namespace procam::unit {

bool EyeImageCache::sameEye(const hw::sim::EyeView& eye) const {
  const auto& a = eye_.model;
  const auto& b = eye.model;
  return a.K == b.K && a.dist == b.dist && a.dist_count == b.dist_count && a.size == b.size &&
         eye_.world_to_eye.R == eye.world_to_eye.R && eye_.world_to_eye.T == eye.world_to_eye.T;
}

// LightTransport::eyeImage's geometry, kept: the same rays, hits and contributions.
void EyeImageCache::cast(const hw::sim::EyeView& eye) {
  const hw::sim::Scene& scene = world_.scene();
  const cv::Size size = eye.model.size;
  const std::size_t n = static_cast<std::size_t>(size.area());
  projectors_ = static_cast<std::size_t>(world_.projectorCount());
  hit_.assign(n, 0);
  ambient_.assign(n, 0.0);
  mirror_.assign(n * projectors_, -1);
  factor_.assign(n * projectors_, 0.f);
  const cv::Vec3d centre = eye.position_mm();
  const cv::Matx33d Rt = eye.world_to_eye.R.t();
  const double ambient = world_.installation().ambient;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(size.width) +
                            static_cast<std::size_t>(x);
      const cv::Point2d nrm =
          eye.model.pixelToNormalized({static_cast<double>(x), static_cast<double>(y)});
      cv::Vec3d dir = Rt * cv::Vec3d(nrm.x, nrm.y, 1.0);
      dir /= cv::norm(dir);
      const auto hit = scene.cast({centre, dir});
      if (!hit) continue;
      hit_[p] = 1;
      ambient_[p] = ambient * hit->albedo;
      for (std::size_t j = 0; j < projectors_; ++j) {
        const hw::sim::Contribution c = hw::sim::contributionAt(
            scene, world_.projector(static_cast<int>(j)), hit->point, hit->normal, hit->albedo,
            hit->specular, hit->shininess, -dir, hw::sim::Scene::Filter::All);
        mirror_[p * projectors_ + j] = c.pixel;
        factor_[p * projectors_ + j] = c.factor;
      }
    }
  eye_ = eye;
  scene_version_ = world_.sceneVersion();
  device_version_ = world_.deviceVersion();
  valid_ = true;
  ++casts_;
}

std::expected<cv::Mat, std::string> EyeImageCache::image(const hw::sim::EyeView& eye,
                                                         const std::vector<cv::Mat>& words,
                                                         std::int64_t frame) {
  if (static_cast<int>(words.size()) != world_.projectorCount())
    return std::unexpected("eye image: " + std::to_string(words.size()) +
                           " projector frames, expected one per projector (" +
                           std::to_string(world_.projectorCount()) + ")");
  for (int j = 0; j < world_.projectorCount(); ++j) {
    const cv::Mat& w = words[static_cast<std::size_t>(j)];
    if (!w.empty() &&
        (w.type() != CV_32SC1 || w.size() != world_.projector(j).model.size || !w.isContinuous()))
      return std::unexpected("eye image: projector " + std::to_string(j) +
                             ": expected continuous CV_32SC1 slot words of its size " +
                             std::to_string(world_.projector(j).model.size.width) + "x" +
                             std::to_string(world_.projector(j).model.size.height));
  }
  const hw::sim::ProjectorClock& clock = world_.clock();
  const sched::TimePoint mid =
      clock.frameStart(frame) + (clock.frameStart(frame + 1) - clock.frameStart(frame)) / 2;
  world_.setTime(mid);
  if (!valid_ || !sameEye(eye) || scene_version_ != world_.sceneVersion() ||
      device_version_ != world_.deviceVersion())
    cast(eye);
  // Fraction of the frame each slot lasts (as eyeImage weighs them).
  const std::int64_t f = clock.frameAt(mid);
  const double period =
      static_cast<double>((clock.frameStart(f + 1) - clock.frameStart(f)).count());
  const int slots = clock.slotsPerFrame();
  std::vector<float> share(static_cast<std::size_t>(slots));
  for (int k = 0; k < slots; ++k) {
    const sched::TimePoint end =
        k + 1 < slots ? clock.slotStart(f, k + 1) : clock.frameStart(f + 1);
    share[static_cast<std::size_t>(k)] =
        static_cast<float>(static_cast<double>((end - clock.slotStart(f, k)).count()) / period);
  }
  std::vector<double> leak(projectors_);
  for (std::size_t j = 0; j < projectors_; ++j)
    leak[j] = 1.0 / world_.projector(static_cast<int>(j)).contrast;
  const cv::Size size = eye_.model.size;
  cv::Mat out(size, CV_32FC1, cv::Scalar(0));
  auto* o = out.ptr<float>(0);
  for (std::size_t p = 0; p < hit_.size(); ++p) {
    if (!hit_[p]) continue;
    double light = ambient_[p];
    for (std::size_t j = 0; j < projectors_; ++j) {
      const std::int32_t m = mirror_[p * projectors_ + j];
      if (m < 0) continue;
      const cv::Mat& w = words[j];
      double on = 0;
      if (!w.empty()) {
        const std::uint32_t word = w.ptr<std::uint32_t>(0)[m];
        for (int k = 0; k < slots; ++k)
          if ((word >> k) & 1u) on += share[static_cast<std::size_t>(k)];
      }
      light += factor_[p * projectors_ + j] * (leak[j] + (1.0 - leak[j]) * on);
    }
    o[p] = static_cast<float>(light);
  }
  return out;
}

}  // namespace procam::unit
