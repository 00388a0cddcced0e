// The devices of an installation file: each projector's and camera's true lens (size, focal,
// principal point, distortion) and pose (position, the point it looks at, its up direction), and
// the camera's sensor.
#include <cmath>

#include "hw/sim/installation_sections.hpp"

namespace procam::hw::sim::detail {
namespace {

constexpr double kMaxCoord = 100000;

void readLens(MapReader& m, vision::CameraModel& model) {
  double size[2] = {0, 0};
  if (m.numbers("size_px", size, 2, 16, 16384, true)) {
    if (size[0] != std::floor(size[0]) || size[1] != std::floor(size[1]))
      m.reject("size_px", "two whole numbers of pixels");
    model.size = cv::Size(static_cast<int>(size[0]), static_cast<int>(size[1]));
  }
  double focal[2] = {500, 500};
  m.numbers("focal_px", focal, 2, 1, 1e6, true);
  double pp[2] = {(size[0] - 1) * 0.5, (size[1] - 1) * 0.5};
  m.numbers("principal_px", pp, 2, -1e5, 1e5);
  model.K = cv::Matx33d(focal[0], 0, pp[0], 0, focal[1], pp[1], 0, 0, 1);

  // 4, 5 or 8 coefficients, as OpenCV (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
  const std::string expected =
      "a list of 4, 5 or 8 numbers (k1 k2 p1 p2 [k3 [k4 k5 k6]]), each "
      "-100 to 100";
  model.dist = {};
  model.dist_count = 5;
  if (auto d = m.find("distortion")) {
    const std::size_t n = d->IsSequence() ? d->size() : 0;
    if (n != 4 && n != 5 && n != 8) {
      m.reject("distortion", expected);
    } else {
      double v[8] = {};
      if (m.numbers("distortion", v, n, -100, 100)) {
        for (std::size_t i = 0; i < n; ++i) model.dist[static_cast<int>(i)] = v[i];
        model.dist_count = static_cast<int>(n);
      }
    }
  }
  auto ok = model.validate("lens");
  if (!ok) m.reject("focal_px", ok.error());
}

// position + look_at + up: the device's z looks at the target, its y points away from `up`.
void readPose(MapReader& m, DeviceSpec& d) {
  cv::Vec3d look{0, 0, 0}, up{0, 0, 1};
  const bool p = readVec3(m, "position_mm", d.position_mm, -kMaxCoord, kMaxCoord, true);
  const bool l = readVec3(m, "look_at_mm", look, -kMaxCoord, kMaxCoord, true);
  readVec3(m, "up", up, -1e6, 1e6, false);
  if (!p || !l) return;
  cv::Vec3d z = look - d.position_mm;
  if (cv::norm(z) < 1) {
    m.reject("look_at_mm", "a point at least 1 mm from position_mm");
    return;
  }
  z /= cv::norm(z);
  cv::Vec3d x = z.cross(up);
  if (cv::norm(x) < 1e-6 * (1 + cv::norm(up))) {
    if (m.has("up"))
      m.reject("up", "a direction not parallel to the line of sight");
    else
      m.reject("look_at_mm",
               "a line of sight not along the default up (0, 0, 1): give 'up' for "
               "a device looking straight up or down");
    return;
  }
  x /= cv::norm(x);
  const cv::Vec3d y = z.cross(x);
  d.world_to_device.R = cv::Matx33d(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  d.world_to_device.T = -(d.world_to_device.R * d.position_mm);
}

void readDevice(MapReader& m, DeviceSpec& d) {
  if (m.string("name", d.name, kNameExpected, true) && !isName(d.name))
    m.reject("name", kNameExpected);
  readLens(m, d.model);
  readPose(m, d);
}

}  // namespace

void readProjector(MapReader& m, ProjectorSpec& p) {
  readDevice(m, p);
  m.number("brightness", p.brightness, 0, 1e6);
  m.number("contrast", p.contrast, 1, 1e7);
  m.finish();
}

void readCamera(MapReader& m, CameraSpec& c) {
  readDevice(m, c);
  if (auto s = section(m, "sensor")) {
    CameraSensorSpec& x = c.sensor;
    s->number("sensitivity_e_per_us", x.sensitivity_e_per_us, 0, 1e9);
    s->number("full_well_e", x.full_well_e, 1, 1e9);
    s->number("read_noise_e", x.read_noise_e, 0, 1e6);
    s->boolean("shot_noise", x.shot_noise);
    s->number("gain", x.gain, 0, 1e4);
    s->number("gamma", x.gamma, 0.1, 10);
    s->integer("bits", x.bits, 8, 16);
    s->number("defocus_px", x.defocus_px, 0, 20);
    s->finish();
  }
  m.finish();
}

}  // namespace procam::hw::sim::detail
