#pragma once
// Light transport in the simulated office: what a camera records during one exposure, and what a
// viewer's eye sees over a whole frame.
//
// A camera pixel's signal is the light of the surface point it sees: ambient light times albedo,
// plus, for every projector that lights the point (not shadowed), the light of the binary planes
// that projector showed while the shutter was open, each plane weighted by how long the exposure
// overlapped its slot on the projectors' true clock (so a trigger half a slot late mixes two
// planes, as on a real unit). An off mirror still leaks 1/contrast of the light. Then the sensor
// (camera_sensor.hpp): defocus, shot and read noise, gain, response, quantisation.
//
//   auto inst = loadInstallationFile("hw/installations/office1998.yaml");
//   auto world = OfficeWorld::create(*inst);
//   LightTransport light(**world);
//   light.show(projector, frame, packed);                       // what the projector displays
//   auto image = light.capture(exposureFor(event, latency));   // a camera frame for a trigger
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/light_transport_cache.hpp"
#include "hw/sim/office_world.hpp"
#include "hw/sim/projector_frames.hpp"
#include "sched/trigger_sink.hpp"

namespace procam::hw::sim {

struct Exposure {
  int camera = 0;
  sched::TimePoint start{};
  sched::Nanos duration{0};
};

// The exposure a trigger starts: the camera opens `latency` after the trigger fired.
Exposure exposureFor(const sched::TriggerEvent& event, sched::Nanos latency = sched::Nanos(0));

// A viewer's eye as a pinhole camera (no distortion needed, but allowed).
struct EyeView {
  vision::CameraModel model;
  vision::Pose world_to_eye;
  cv::Vec3d position_mm() const { return world_to_eye.centreOfTarget(); }
};
// An eye at `position` looking at `target` (up = +z), with a horizontal field of view.
EyeView eyeLookingAt(const cv::Vec3d& position_mm, const cv::Vec3d& target_mm, cv::Size size,
                     double horizontal_fov_deg);

class LightTransport {
 public:
  explicit LightTransport(OfficeWorld& world, PlaneWordFn word = packedWord32);

  // From `frame` on (of the projectors' clock) projector j shows `packed` (bit k = slot k).
  std::expected<void, std::string> show(int projector, std::int64_t frame, const cv::Mat& packed);
  DisplayedFrames& frames(int projector) { return frames_[static_cast<std::size_t>(projector)]; }

  // The image the camera reads out (CV_8U or CV_16U per its sensor). Moves the world to the
  // exposure's middle first (walking objects step at motion_step_us).
  std::expected<cv::Mat, std::string> capture(const Exposure& exposure);
  // The noise-free mean photo-electrons per pixel (CV_32F), before defocus: what capture()
  // feeds the sensor. Tests compare against it.
  std::expected<cv::Mat, std::string> signal(const Exposure& exposure);

  // What an eye sees: the light from each point toward the eye averaged over the projector frame
  // containing t (every slot weighted by its length), in scene radiance units (CV_32F, ambient x
  // albedo + sum of projector light). No noise, no sensor: the display as a person sees it.
  cv::Mat eyeImage(const EyeView& eye, sched::TimePoint t);

  // Ground truth at the world's current time, per camera pixel (after capture/prepare):
  // CV_32F depth along the camera's z in mm (NaN: nothing), CV_32FC3 world points (NaN),
  // CV_32S surface ids (0 none), and per projector CV_32FC2 the continuous projector pixel that
  // lights it (NaN where unlit or shadowed).
  void prepare(int camera, sched::TimePoint t);
  cv::Mat trueDepth(int camera);
  cv::Mat truePoints(int camera);
  cv::Mat trueSurfaces(int camera);
  cv::Mat trueProjectorPixels(int camera, int projector);
  // Pixels recomputed by the last cache update of `camera` (for the benchmark and tests).
  std::size_t lastRecomputed(int camera) const {
    return last_recomputed_[static_cast<std::size_t>(camera)];
  }
  // Times `camera`'s static layer was computed (devices moved, objects came to rest or moved).
  std::size_t cacheRebuilds(int camera) const {
    const auto& c = caches_[static_cast<std::size_t>(camera)];
    return c ? c->rebuilds() : 0;
  }

  OfficeWorld& world() { return world_; }

 private:
  CameraCache& cache(int camera);
  std::expected<void, std::string> check(const Exposure& e) const;
  void accumulate(const Exposure& e, const CameraLayer& layer, cv::Mat& out);

  OfficeWorld& world_;
  std::vector<DisplayedFrames> frames_;
  std::vector<std::unique_ptr<CameraCache>> caches_;
  std::vector<std::size_t> last_recomputed_;
};

}  // namespace procam::hw::sim
