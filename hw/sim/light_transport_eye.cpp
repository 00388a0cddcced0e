// The viewer's eye image: what a person at the eye position sees of the office and the display,
// the light of each slot averaged over one projector frame (the eye integrates far longer than a
// slot, so a pattern and its complement in one frame add up to flat light, I3). Cast afresh for
// every call: the eye moves, so there is nothing to cache.
#include <cmath>

#include "hw/sim/light_contribution.hpp"
#include "hw/sim/light_transport.hpp"

namespace procam::hw::sim {

cv::Mat LightTransport::eyeImage(const EyeView& eye, sched::TimePoint t) {
  world_.setTime(t);
  const Scene& scene = world_.scene();
  const ProjectorClock& clock = world_.clock();
  const std::int64_t frame = clock.frameAt(t);
  const double period =
      static_cast<double>((clock.frameStart(frame + 1) - clock.frameStart(frame)).count());
  // Fraction of the frame each slot lasts.
  std::vector<float> share(static_cast<std::size_t>(clock.slotsPerFrame()));
  for (int k = 0; k < clock.slotsPerFrame(); ++k) {
    const sched::TimePoint end =
        k + 1 < clock.slotsPerFrame() ? clock.slotStart(frame, k + 1) : clock.frameStart(frame + 1);
    share[static_cast<std::size_t>(k)] =
        static_cast<float>(static_cast<double>((end - clock.slotStart(frame, k)).count()) / period);
  }

  const cv::Size size = eye.model.size;
  const cv::Vec3d centre = eye.position_mm();
  const cv::Matx33d Rt = eye.world_to_eye.R.t();
  const double ambient = world_.installation().ambient;
  cv::Mat out(size, CV_32FC1, cv::Scalar(0));
  for (int y = 0; y < size.height; ++y) {
    auto* row = out.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const cv::Point2d n =
          eye.model.pixelToNormalized({static_cast<double>(x), static_cast<double>(y)});
      cv::Vec3d dir = Rt * cv::Vec3d(n.x, n.y, 1.0);
      dir /= cv::norm(dir);
      const auto hit = scene.cast({centre, dir});
      if (!hit) continue;
      double light = ambient * hit->albedo;
      for (int j = 0; j < world_.projectorCount(); ++j) {
        const Contribution c =
            contributionAt(scene, world_.projector(j), hit->point, hit->normal, hit->albedo,
                           hit->specular, hit->shininess, -dir, Scene::Filter::All);
        if (c.pixel < 0) continue;
        const double leak = 1.0 / world_.projector(j).contrast;
        const cv::Mat& words = frames(j).wordsFor(frame);
        double on = 0;
        if (!words.empty()) {
          const std::uint32_t w = words.ptr<std::uint32_t>(0)[c.pixel];
          for (int k = 0; k < clock.slotsPerFrame(); ++k)
            if ((w >> k) & 1u) on += share[static_cast<std::size_t>(k)];
        }
        light += c.factor * (leak + (1.0 - leak) * on);
      }
      row[x] = static_cast<float>(light);
    }
  }
  return out;
}

}  // namespace procam::hw::sim
