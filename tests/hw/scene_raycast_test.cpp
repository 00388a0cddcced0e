// Ray casting against hits worked out by hand: each primitive, the nearest of several, object
// poses, texture look-up, filters and shadow rays.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "hw/sim/scene.hpp"
#include "tests/hw/office_fixtures.hpp"

namespace procam::hw::sim {
namespace {

PartSpec part(const std::string& name, ShapeSpec s, double albedo) {
  PartSpec p;
  p.name = name;
  p.shape = s;
  p.material.albedo = albedo;
  return p;
}

ShapeSpec box(cv::Vec3d lo, cv::Vec3d hi) {
  ShapeSpec s;
  s.kind = ShapeKind::Box;
  s.a = lo;
  s.b = hi;
  return s;
}

// A 2 m room with a box, a cylinder, a sphere on the floor.
Installation smallRoom() {
  Installation inst;
  inst.room.size_mm = {2000, 2000, 2000};
  inst.room.floor_albedo = 0.3;
  inst.room.wall_albedo = 0.6;
  ObjectSpec things;
  things.name = "things";
  things.parts.push_back(part("box", box({100, 100, 0}, {300, 300, 400}), 0.5));
  ShapeSpec cyl;
  cyl.kind = ShapeKind::Cylinder;
  cyl.a = {1000, 1000, 0};
  cyl.radius = 100;
  cyl.height = 500;
  things.parts.push_back(part("cyl", cyl, 0.4));
  ShapeSpec sph;
  sph.kind = ShapeKind::Sphere;
  sph.a = {1500, 500, 1000};
  sph.radius = 200;
  things.parts.push_back(part("ball", sph, 0.7));
  inst.objects.push_back(things);
  return inst;
}

Scene sceneOf(const Installation& inst) {
  auto s = Scene::fromInstallation(inst);
  if (!s) throw std::runtime_error(s.error());
  return std::move(*s);
}

Ray ray(cv::Vec3d o, cv::Vec3d d) {
  return {o, d / cv::norm(d)};
}

TEST(SceneRaycast, WallsFloorAndCeilingAtTheirDistance) {
  const Scene s = sceneOf(smallRoom());
  auto h = s.cast(ray({1000, 1500, 1500}, {0, 1, 0}));  // north: wall at y = 2000
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 500, 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "room.wall_north");
  EXPECT_NEAR(h->normal[1], -1, 1e-12);  // facing back toward the ray
  EXPECT_DOUBLE_EQ(h->albedo, 0.6);
  h = s.cast(ray({1700, 1700, 1000}, {0, 0, -1}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1000, 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "room.floor");
  EXPECT_NEAR(h->normal[2], 1, 1e-12);
  // A diagonal ray into the corner region: x hits 2000 after 1000*sqrt(2) along (1, 1, 0)/sqrt2
  // from (1000, 500): y reaches 1500 < 2000, so the east wall.
  h = s.cast(ray({1000, 500, 1500}, {1, 1, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1000 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "room.wall_east");
  EXPECT_NEAR(h->point[1], 1500, 1e-9);
}

TEST(SceneRaycast, BoxCylinderAndSphereHitsMatchHandWork) {
  const Scene s = sceneOf(smallRoom());
  // Down onto the box top at z = 400 from z = 1000.
  auto h = s.cast(ray({200, 200, 1000}, {0, 0, -1}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 600, 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "things.box");
  EXPECT_NEAR(h->normal[2], 1, 1e-12);
  // Along -x onto the box's east face x = 300.
  h = s.cast(ray({900, 200, 200}, {-1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 600, 1e-9);
  EXPECT_NEAR(h->normal[0], 1, 1e-12);
  // Cylinder side, radius 100 around (1000, 1000): from x = 500 along +x, hit at x = 900.
  h = s.cast(ray({500, 1000, 250}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 400, 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "things.cyl");
  EXPECT_NEAR(h->normal[0], -1, 1e-12);
  // Off-axis chord: y offset 60 -> x = 1000 - sqrt(100^2 - 60^2) = 920.
  h = s.cast(ray({500, 1060, 250}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->point[0], 920, 1e-9);
  // Cylinder cap from above: z = 500.
  h = s.cast(ray({1030, 1020, 1500}, {0, 0, -1}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1000, 1e-9);
  EXPECT_NEAR(h->normal[2], 1, 1e-12);
  // Above the cylinder's top: passes to the floor.
  h = s.cast(ray({500, 1000, 600}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_EQ(s.surfaceName(h->surface), "room.wall_east");
  // Sphere: centre (1500, 500, 1000), r 200; from x = 500 along +x -> x = 1300.
  h = s.cast(ray({500, 500, 1000}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 800, 1e-9);
  EXPECT_EQ(s.surfaceName(h->surface), "things.ball");
  EXPECT_DOUBLE_EQ(h->albedo, 0.7);
  // 45 degrees: a ray at height offset 200 sin(45) meets the sphere where its normal is 45 deg.
  const double off = 200 * std::sqrt(0.5);
  h = s.cast(ray({500, 500, 1000 + off}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->point[0], 1500 - off, 1e-9);
  EXPECT_NEAR(h->normal[2], std::sqrt(0.5), 1e-9);
}

TEST(SceneRaycast, NearestOfSeveralAndTheRangeLimits) {
  const Scene s = sceneOf(smallRoom());
  // Along +x at the box's height through the box (x 100..300) and then the walls.
  const Ray r = ray({10, 200, 200}, {1, 0, 0});
  auto h = s.cast(r);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 90, 1e-9);
  // Starting past the box: the east wall at 2000.
  h = s.cast(r, 400);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1990, 1e-9);
  EXPECT_FALSE(s.cast(r, 1e-3, 50));
  EXPECT_TRUE(s.occluded(r, 1e-3, 100));
  EXPECT_FALSE(s.occluded(r, 1e-3, 89));
  EXPECT_FALSE(s.occluded(r, 400, 1980));
}

TEST(SceneRaycast, ObjectPosesMoveTheirPartsAndFiltersSelectThem) {
  Installation inst = smallRoom();
  ObjectSpec mover;
  mover.name = "mover";
  mover.movable = true;
  mover.position_mm = {1000, 300, 0};
  mover.rotation_deg = {0, 0, 90};
  // A 400 (x) by 100 (y) slab in its own frame; turned 90 deg about z it spans y 100..500.
  mover.parts.push_back(part("slab", box({-200, -50, 0}, {200, 50, 300}), 0.9));
  inst.objects.push_back(mover);
  Scene s = sceneOf(inst);
  const int m = s.objectIndex("mover");
  ASSERT_GE(m, 0);
  EXPECT_TRUE(s.movable(m));
  const Ray r = ray({500, 450, 100}, {1, 0, 0});
  auto h = s.cast(r);
  ASSERT_TRUE(h);
  EXPECT_EQ(s.surfaceName(h->surface), "mover.slab");
  EXPECT_NEAR(h->point[0], 950, 1e-9);  // turned: its 100 mm side faces -x
  EXPECT_NEAR(h->normal[0], -1, 1e-9);
  EXPECT_EQ(s.surfaceName(s.cast(r, 1e-3, 1e300, Scene::Filter::Fixed)->surface), "room.wall_east");
  EXPECT_FALSE(s.cast(ray({500, 1500, 100}, {1, 0, 0}), 1e-3, 1e300, Scene::Filter::Movable));
  const auto v0 = s.version();
  s.setObjectPose(m, poseFromPlacement({1000, 1500, 0}, {0, 0, 90}));
  EXPECT_GT(s.version(), v0);
  EXPECT_EQ(s.surfaceName(s.cast(r)->surface), "room.wall_east");
  h = s.cast(ray({500, 1450, 100}, {1, 0, 0}));
  ASSERT_TRUE(h);
  EXPECT_EQ(s.surfaceName(h->surface), "mover.slab");
  EXPECT_NEAR(h->t, 450, 1e-9);
}

TEST(SceneRaycast, TexturedQuadLooksUpItsImage) {
  // A 2x2 texture: left column black, right column white (sRGB 255 -> 1 linear).
  const auto dir = std::filesystem::temp_directory_path() / "procam_scene_texture_test";
  std::filesystem::create_directories(dir);
  cv::Mat img(2, 2, CV_8UC1, cv::Scalar(0));
  img.col(1).setTo(255);
  ASSERT_TRUE(cv::imwrite((dir / "t.png").string(), img));
  Installation inst = smallRoom();
  ObjectSpec poster;
  poster.name = "poster";
  ShapeSpec q;
  q.kind = ShapeKind::Quad;
  q.a = {1, 400, 1500};  // on the west wall: u north, v down
  q.b = {0, 400, 0};
  q.c = {0, 0, -400};
  PartSpec p = part("print", q, 0.8);
  p.material.texture = (dir / "t.png").string();
  poster.parts.push_back(p);
  inst.objects.push_back(poster);
  const Scene s = sceneOf(inst);
  // s = 0.1 (left, black) and s = 0.9 (right, white) at mid height.
  auto dark = s.cast(ray({1000, 440, 1300}, {-1, 0, 0}));
  auto bright = s.cast(ray({1000, 760, 1300}, {-1, 0, 0}));
  ASSERT_TRUE(dark && bright);
  EXPECT_EQ(s.surfaceName(dark->surface), "poster.print");
  EXPECT_NEAR(dark->albedo, 0.0, 1e-6);
  EXPECT_NEAR(bright->albedo, 0.8, 1e-6);
  // Halfway across, the bilinear look-up gives the mean.
  auto mid = s.cast(ray({1000, 600, 1300}, {-1, 0, 0}));
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->albedo, 0.4, 1e-6);
  std::filesystem::remove_all(dir);
}

TEST(SceneRaycast, ShippedOfficeHasTheSeedsFurniture) {
  const Installation inst = test::officeInstallation();
  const Scene s = sceneOf(inst);
  for (const char* name : {"room.floor", "room.wall_north", "desk.top", "board.face",
                           "poster.print", "person.torso", "person.head"})
    EXPECT_NE(s.surfaceId(name), kNoSurface) << name;
  // Straight down onto the desk top (z = 750) at a point the board does not cover.
  auto h = s.cast(ray({1000, 2500, 2000}, {0, 0, -1}));
  ASSERT_TRUE(h);
  EXPECT_EQ(s.surfaceName(h->surface), "desk.top");
  EXPECT_NEAR(h->t, 1250, 1e-9);
  // Horizontally north at z = 1000 through the middle: the board leans there, in front of the
  // wall. Its front face rises from y = 2888 - 12 cos(15) at z = 750 with slope tan(15 deg).
  h = s.cast(ray({1524, 1000, 1000}, {0, 1, 0}));
  ASSERT_TRUE(h);
  EXPECT_EQ(s.surfaceName(h->surface), "board.face");
  const double deg = 3.14159265358979323846 / 180;
  const double y_front =
      2888 - 12 * std::cos(15 * deg) + (250 - 12 * std::sin(15 * deg)) * std::tan(15 * deg);
  EXPECT_NEAR(h->point[1], y_front, 1e-6);
}

}  // namespace
}  // namespace procam::hw::sim
