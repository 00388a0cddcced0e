#pragma once
// An installation: the geometry of one simulated office (room, furniture, a poster, a board, a
// walking person) and where the unit's projectors and cameras hang in it, with their true lens
// models. The unit description (hw/unit_description.hpp) names the devices and their timing; this
// file carries their geometry under the same names. Read from YAML (docs/simulated_office.md lists
// every key); every problem is reported as "FILE:LINE: key 'a.b': value 'X': expected ...", all at
// once, one a line. No exception leaves these functions.
//
// World frame: millimetres, origin at the south-west corner of the floor, x east, y north, z up.
// Device frames are OpenCV's (x right, y down, z forward).
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/unit_description.hpp"
#include "vision/camera_model.hpp"

namespace procam::hw::sim {

enum class ShapeKind { Quad, Box, Cylinder, Sphere };

// One primitive in its object's frame (mm).
struct ShapeSpec {
  ShapeKind kind = ShapeKind::Quad;
  // Quad: corner, edge u, edge v (the texture's top-left corner, top edge, left edge).
  // Box: min corner, max corner (axis-aligned in the object frame).
  // Cylinder: centre of the base disc in `a`, axis along the object's +z; radius, height.
  // Sphere: centre in `a`; radius.
  cv::Vec3d a{0, 0, 0}, b{0, 0, 0}, c{0, 0, 0};
  double radius = 0, height = 0;
};

struct MaterialSpec {
  double albedo = 0.5;    // diffuse reflectance, 0..1
  double specular = 0.0;  // Blinn-Phong weight of a glossy highlight (0: matte)
  double shininess = 20;  // Blinn-Phong exponent
  std::string texture;    // PNG, absolute (written relative to the installation file) ("" none)
};

struct PartSpec {
  std::string name;
  ShapeSpec shape;
  MaterialSpec material;
};

struct Waypoint {
  double t_s = 0;
  cv::Vec3d position_mm{0, 0, 0};
  double heading_deg = 0;  // rotation about +z
};

struct PathSpec {
  std::vector<Waypoint> waypoints;  // increasing t_s; empty: the object does not walk
  bool loop = true;                 // time wraps modulo the last waypoint's t_s
};

struct ObjectSpec {
  std::string name;
  cv::Vec3d position_mm{0, 0, 0};
  cv::Vec3d rotation_deg{0, 0, 0};  // about x, then y, then z (world axes)
  bool movable = false;             // may be moved while the unit runs (the board)
  PathSpec path;                    // a walking object is movable
  std::vector<PartSpec> parts;
};

struct RoomSpec {
  cv::Vec3d size_mm{3048, 3048, 3048};  // 10 x 10 x 10 ft
  double floor_albedo = 0.3, ceiling_albedo = 0.8, wall_albedo = 0.7;
};

// Where a device hangs and how its lens maps rays to pixels.
struct DeviceSpec {
  std::string name;
  vision::CameraModel model;     // K, distortion, size
  vision::Pose world_to_device;  // X_dev = R X_world + T
  cv::Vec3d position_mm{0, 0, 0};
  // Derived (OfficeWorld::create): the normalised undistorted (x/z, y/z) bounds the image covers,
  // with a margin. Points outside never reach the image, however the distortion polynomial folds.
  cv::Rect2d field;
};

struct ProjectorSpec : DeviceSpec {
  double brightness = 1.0;  // irradiance on a surface square to the beam at 1 m, mirrors on
  double contrast = 500;    // on/off: an off mirror still sends 1/contrast of the light
};

struct CameraSensorSpec {
  double sensitivity_e_per_us = 120;  // electrons per microsecond per unit of scene radiance
  double full_well_e = 10000;
  double read_noise_e = 8;
  bool shot_noise = true;
  double gain = 1.0;      // linear; 1 maps the full well to full scale
  double gamma = 1.0;     // response: level = (signal / full scale)^(1/gamma)
  int bits = 8;           // 8: CV_8U; 9..16: CV_16U with 2^bits - 1 full scale
  double defocus_px = 0;  // Gaussian blur sigma in pixels (0: sharp)
};

struct CameraSpec : DeviceSpec {
  CameraSensorSpec sensor;
};

struct FrameClockSpec {
  double rate_hz = 60;
  int slots_per_frame = 24;
  double rate_error_ppm = 0;  // the projectors' clock against the unit's nominal rate
  double phase_us = 0;        // start of frame 0 after time 0
  double jitter_us = 0;       // standard deviation of the frame-start edge timestamps
};

struct Installation {
  std::string name;
  std::string description;
  std::string source_file;
  std::string unit;  // the unit description these devices belong to ("" unnamed)
  std::uint64_t seed = 1998;
  double ambient = 0.004;         // uniform irradiance of the room's own light
  double motion_step_us = 16667;  // walking objects move in steps of this (the caches' rhythm)
  RoomSpec room;
  std::vector<ObjectSpec> objects;
  std::vector<ProjectorSpec> projectors;
  std::vector<CameraSpec> cameras;
  PathSpec viewer;  // the walking viewer's eye positions (empty: none)
  FrameClockSpec clock;
};

std::expected<Installation, std::string> loadInstallationFile(const std::string& path);
// `name_for_messages` stands for the file in messages; textures resolve against `base_dir`.
std::expected<Installation, std::string> parseInstallationText(const std::string& text,
                                                               const std::string& name_for_messages,
                                                               const std::string& base_dir);

// The same devices in both: every projector and camera of the unit has geometry here under its
// name, with the same resolution, and the frame rates agree. One line per mismatch.
std::expected<void, std::string> checkAgainstUnit(const Installation& inst,
                                                  const hw::UnitDescription& unit);

}  // namespace procam::hw::sim
