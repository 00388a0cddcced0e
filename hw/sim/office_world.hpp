#pragma once
// The simulated office at one moment: the scene with every object where it is at the current
// time, the true device models and poses, and the projectors' frame clock. Walking objects follow
// their paths in steps of motion_step_us (so the light transport's caches change at that rhythm,
// not at every capture); the board and other movable objects move when told to; devices can be
// knocked (a projector turned by a degree) to test autocalibration. Version counters tell the
// light transport what to recompute.
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/sim/installation.hpp"
#include "hw/sim/scene.hpp"
#include "hw/sim/sim_frame_edges.hpp"
#include "sched/time.hpp"
#include "vision/camera_model.hpp"

namespace procam::hw::sim {

class OfficeWorld {
 public:
  static std::expected<std::unique_ptr<OfficeWorld>, std::string> create(Installation inst);

  const Installation& installation() const { return inst_; }
  const Scene& scene() const { return scene_; }
  const ProjectorClock& clock() const { return clock_; }

  int projectorCount() const { return static_cast<int>(inst_.projectors.size()); }
  int cameraCount() const { return static_cast<int>(inst_.cameras.size()); }
  int projectorIndex(const std::string& name) const;  // -1 when absent
  int cameraIndex(const std::string& name) const;
  // The true devices (ground truth for calibration tests).
  const ProjectorSpec& projector(int i) const {
    return inst_.projectors[static_cast<std::size_t>(i)];
  }
  const CameraSpec& camera(int i) const { return inst_.cameras[static_cast<std::size_t>(i)]; }
  // Camera i and projector j as a calibrated pair would describe them (X_proj = R X_cam + T).
  vision::ProCamRig trueRig(int camera, int projector) const;

  // Moves the walking objects (and the viewer) to time t, quantised down to motion_step_us.
  void setTime(sched::TimePoint t);
  sched::TimePoint time() const { return time_; }
  // Places a movable object (the board): object frame -> world. Fixed objects refuse: the light
  // transport keeps their light cached for good.
  std::expected<void, std::string> moveObject(const std::string& name,
                                              const vision::Pose& object_to_world);
  // Holds a walking object where it stands (walking = false), or lets it walk on from there
  // (true): its path's clock stops while it is held and resumes where it stopped, so the walk
  // goes on from the same point (a person asked to stand still while the board is calibrated).
  // Objects without a path refuse.
  std::expected<void, std::string> setWalking(const std::string& name, bool walking);
  // Knocks a device: new world -> device pose (the lens stays). Everything seen by or lit from
  // it is recomputed.
  void setProjectorPose(int i, const vision::Pose& world_to_device);
  void setCameraPose(int i, const vision::Pose& world_to_device);
  void setCameraSensor(int i, const CameraSensorSpec& sensor) {
    inst_.cameras[static_cast<std::size_t>(i)].sensor = sensor;
  }

  // The walking viewer's eye at time t (nullopt when the installation has no viewer path).
  std::optional<cv::Vec3d> viewerEye(sched::TimePoint t) const;

  // Ground truth: the projector pixel (with its lens distortion) that lights a world point, or
  // nullopt when the point is outside its image, faces away, or (check_shadow) is shadowed.
  std::optional<cv::Point2d> projectorPixelAt(int projector, const cv::Vec3d& world_point,
                                              bool check_shadow = true) const;

  std::uint64_t sceneVersion() const { return scene_.version(); }
  std::uint64_t deviceVersion() const { return device_version_; }

 private:
  OfficeWorld(Installation inst, Scene scene);
  void applyPaths(double t_s);
  // Per object: how far its path's clock lags the world's (the time it was held), and whether
  // it is held now (since held_at_s).
  struct Walk {
    double lag_s = 0;
    bool held = false;
    double held_at_s = 0;
  };
  double stepTime() const;

  Installation inst_;
  Scene scene_;
  ProjectorClock clock_;
  sched::TimePoint time_{};
  std::int64_t motion_step_index_ = 0;
  std::uint64_t device_version_ = 0;
  std::vector<Walk> walks_;  // by inst_.objects index
};

// The pose on a path at time t_s (linear between waypoints, heading about z; looped paths wrap).
vision::Pose poseOnPath(const PathSpec& path, double t_s, const vision::Pose& placement);
// The point of a device's image a world point falls on: distortion applied, NaN outside the
// field the lens covers (so strong distortion cannot fold far-off points back into the image).
cv::Point2d projectToDevice(const DeviceSpec& device, const cv::Vec3d& world_point);

}  // namespace procam::hw::sim
