// Light transport against numbers worked out independently: white minus black follows albedo,
// inverse-square distance and the incidence cosine; a late trigger mixes two slots by their
// overlap; the board's shadow on the wall; cached updates after motion equal a fresh computation;
// captures are reproducible from the seed; the eye sees pattern + complement as flat light.
#include <gtest/gtest.h>

#include <cmath>

#include "hw/sim/camera_sensor.hpp"
#include "tests/hw/office_fixtures.hpp"

namespace procam::hw::sim {
namespace {

using sched::Nanos;

constexpr std::uint32_t kAllSlots = 0x00FFFFFF;

struct Office {
  std::unique_ptr<OfficeWorld> world;
  std::unique_ptr<LightTransport> light;
  explicit Office(Installation inst = test::officeInstallation()) {
    for (auto& c : inst.cameras) c.sensor = test::idealSensor(16);
    world = test::makeWorld(std::move(inst));
    light = std::make_unique<LightTransport>(*world);
  }
  int proj(const char* name) const { return world->projectorIndex(name); }
  Exposure inSlot(std::int64_t frame, int slot, Nanos offset = Nanos(50'000),
                  Nanos duration = Nanos(500'000), int camera = 0) const {
    return {camera, world->clock().slotStart(frame, slot) + offset, duration};
  }
  cv::Mat shot(const Exposure& e) {
    auto img = light->capture(e);
    EXPECT_TRUE(img) << img.error();
    cv::Mat f;
    img->convertTo(f, CV_64F);
    return f;
  }
};

TEST(LightTransport, WhiteMinusBlackFollowsAlbedoDistanceAndAngle) {
  Office o;
  const int j = o.proj("wall_north");
  const auto& proj = o.world->projector(j);
  const auto& cam = o.world->camera(0);
  const Scene& scene = o.world->scene();
  ASSERT_TRUE(o.light->show(j, 1, test::uniformFrame(proj.model.size, kAllSlots)));
  const cv::Mat white = o.shot(o.inSlot(1, 4));
  ASSERT_TRUE(o.light->show(j, 2, test::uniformFrame(proj.model.size, 0)));
  const cv::Mat black = o.shot(o.inSlot(2, 4));
  const cv::Mat points = o.light->truePoints(0);
  const cv::Mat surfaces = o.light->trueSurfaces(0);
  const cv::Mat lit = o.light->trueProjectorPixels(0, j);

  // Matte surfaces with a known albedo and normal.
  struct Known {
    SurfaceId id;
    double albedo;
    cv::Vec3d normal;
  };
  const Known known[] = {{scene.surfaceId("room.wall_north"), 0.7, {0, -1, 0}},
                         {scene.surfaceId("desk.top"), 0.45, {0, 0, 1}}};
  const double scale = 65535.0 / cam.sensor.full_well_e * cam.sensor.sensitivity_e_per_us * 500.0 *
                       (1.0 - 1.0 / proj.contrast) * proj.brightness;
  int checked[2] = {0, 0};
  double worst = 0;
  for (int y = 0; y < points.rows; y += 3)
    for (int x = 0; x < points.cols; x += 3) {
      if (std::isnan(lit.at<cv::Vec2f>(y, x)[0])) continue;
      for (int k = 0; k < 2; ++k) {
        if (surfaces.at<int>(y, x) != known[k].id) continue;
        const cv::Vec3d P(points.at<cv::Vec3f>(y, x));
        const cv::Vec3d to = proj.position_mm - P;
        const double d_m = cv::norm(to) * 1e-3;
        const double cos_i = known[k].normal.dot(to / cv::norm(to));
        const double predicted = scale * known[k].albedo * cos_i / (d_m * d_m);
        const double measured = white.at<double>(y, x) - black.at<double>(y, x);
        ASSERT_GT(predicted, 1000);  // a meaningful signal
        worst = std::max(worst, std::abs(measured - predicted) / predicted);
        ++checked[k];
      }
    }
  EXPECT_GT(checked[0], 1000);
  EXPECT_GT(checked[1], 100);
  // Quantisation to 16 bits is the only error: well under 0.1 %.
  EXPECT_LT(worst, 1e-3);
}

TEST(LightTransport, TriggerHalfASlotLateMixesTheNeighbouringSlots) {
  Office o;
  const int j = o.proj("wall_north");
  const cv::Size size = o.world->projector(j).model.size;
  // Slot 5 lit, slot 6 dark, everywhere.
  ASSERT_TRUE(o.light->show(j, 3, test::uniformFrame(size, 1u << 5)));
  const Nanos exposure(500'000);
  const cv::Mat a = o.shot(o.inSlot(3, 5, Nanos(60'000), exposure));  // all in slot 5
  const cv::Mat b = o.shot(o.inSlot(3, 6, Nanos(60'000), exposure));  // all in slot 6
  const auto& clock = o.world->clock();
  const Nanos slot = clock.slotStart(3, 6) - clock.slotStart(3, 5);
  const sched::TimePoint start = clock.slotStart(3, 5) + slot / 2;  // half a slot late
  const cv::Mat c = o.shot({0, start, exposure});
  const double in5 = static_cast<double>((clock.slotStart(3, 6) - start).count());
  const double w5 = in5 / static_cast<double>(exposure.count());
  ASSERT_GT(w5, 0.6);
  ASSERT_LT(w5, 0.8);
  const cv::Mat predicted = w5 * a + (1 - w5) * b;
  double worst = 0;
  cv::Mat diff = cv::abs(c - predicted);
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 1.0);  // rounding of the three captures
  // And it is really a mix: visibly below the on-slot image where the wall is lit.
  EXPECT_GT(cv::sum(a - c)[0], 0.2 * cv::sum(a - b)[0]);
}

TEST(LightTransport, ExposureAcrossTheFrameBoundarySeesTheNextFrame) {
  Office o;
  const int j = o.proj("wall_north");
  const cv::Size size = o.world->projector(j).model.size;
  ASSERT_TRUE(o.light->show(j, 4, test::uniformFrame(size, 0)));        // frame 4 dark
  ASSERT_TRUE(o.light->show(j, 5, test::uniformFrame(size, 1u << 0)));  // frame 5: slot 0 lit
  const cv::Mat lit = o.shot(o.inSlot(5, 0));
  const cv::Mat dark = o.shot(o.inSlot(4, 23));
  const auto& clock = o.world->clock();
  const Nanos exposure(500'000);
  const sched::TimePoint start = clock.frameStart(5) - Nanos(200'000);
  const cv::Mat c = o.shot({0, start, exposure});
  const double w = 300'000.0 / 500'000.0;  // the part of the exposure in frame 5's slot 0
  double worst = 0;
  cv::minMaxLoc(cv::abs(c - (w * lit + (1 - w) * dark)), nullptr, &worst);
  EXPECT_LE(worst, 1.0);
}

TEST(LightTransport, BoardShadowsTheWallUntilItIsMoved) {
  Office o;
  const int j = o.proj("wall_north");
  const auto& proj = o.world->projector(j);
  const SurfaceId wall = o.world->scene().surfaceId("room.wall_north");
  ASSERT_TRUE(o.light->show(j, 1, test::uniformFrame(proj.model.size, kAllSlots)));
  ASSERT_TRUE(o.light->show(j, 2, test::uniformFrame(proj.model.size, 0)));
  auto lightOf = [&](std::int64_t on, std::int64_t off) {
    return cv::Mat(o.shot(o.inSlot(on, 4)) - o.shot(o.inSlot(off, 4)));
  };
  cv::Mat diff = lightOf(1, 2);
  const cv::Mat surfaces = o.light->trueSurfaces(0);
  const cv::Mat points = o.light->truePoints(0);
  const cv::Mat lit = o.light->trueProjectorPixels(0, j);
  const Scene& scene = o.world->scene();
  const Bounds board = scene.objectBounds(scene.objectIndex("board"));
  const Bounds desk = scene.objectBounds(scene.objectIndex("desk"));
  const Bounds person = scene.objectBounds(scene.objectIndex("person"));
  std::vector<cv::Point> shadow;  // shadows of the board alone
  int lit_wall = 0;
  for (int y = 0; y < surfaces.rows; ++y)
    for (int x = 0; x < surfaces.cols; ++x) {
      if (surfaces.at<int>(y, x) != wall) continue;
      const cv::Vec3d P(points.at<cv::Vec3f>(y, x));
      const bool in_image = std::isfinite(projectToDevice(proj, P).x);
      if (!in_image) continue;
      cv::Vec3d d = proj.position_mm - P;
      const double len = cv::norm(d);
      const Ray to_proj{P, d / len};
      if (std::isnan(lit.at<cv::Vec2f>(y, x)[0])) {
        // Something between the wall and this projector: the board, the desk or the person.
        const bool by_board = board.hitBy(to_proj, len);
        EXPECT_TRUE(by_board || desk.hitBy(to_proj, len) || person.hitBy(to_proj, len))
            << x << "," << y;
        EXPECT_NEAR(diff.at<double>(y, x), 0.0, 1e-9);
        if (by_board && !desk.hitBy(to_proj, len) && !person.hitBy(to_proj, len))
          shadow.emplace_back(x, y);
      } else {
        ++lit_wall;
        EXPECT_GT(diff.at<double>(y, x), 1000);
      }
    }
  EXPECT_GT(shadow.size(), 200u);
  EXPECT_GT(lit_wall, 5000);

  // Take the board off the desk (onto the floor in the south-east corner): the wall behind it
  // is lit again, through the cache's update of just the affected pixels.
  ASSERT_TRUE(o.world->moveObject("board", poseFromPlacement({2700, 300, 0}, {0, 0, 0})));
  ASSERT_TRUE(o.light->show(j, 6, test::uniformFrame(proj.model.size, kAllSlots)));
  ASSERT_TRUE(o.light->show(j, 7, test::uniformFrame(proj.model.size, 0)));
  diff = lightOf(6, 7);
  EXPECT_GT(o.light->lastRecomputed(0), 0u);
  for (const cv::Point& p : shadow) EXPECT_GT(diff.at<double>(p), 1000) << p;
}

// The walking person and the moved board, through the cache's partial updates, give the same
// signal as an office where they stand still as fixed objects (computed from scratch).
void showLitFrames(OfficeWorld& w, LightTransport& l) {
  for (int j = 0; j < w.projectorCount(); ++j)
    ASSERT_TRUE(l.show(j, 0, test::uniformFrame(w.projector(j).model.size, 0x00AAAAAA)));
}

// The signal of exposure `e` computed from scratch in an office whose person and board stand
// where they are in `moving` now, as fixed objects.
cv::Mat freshSignal(const OfficeWorld& moving, const Exposure& e) {
  Installation still = test::officeInstallation();
  for (auto& c : still.cameras) c.sensor = test::idealSensor(16);
  const Scene& scene = moving.scene();
  for (auto& obj : still.objects) {
    if (obj.name != "person" && obj.name != "board") continue;
    const vision::Pose pose = scene.objectPose(scene.objectIndex(obj.name));
    // Placement angles from the rotation (x, then y, then z: R = Rz Ry Rx).
    const double deg = 180 / 3.14159265358979323846;
    obj.position_mm = pose.T;
    obj.rotation_deg = {std::atan2(pose.R(2, 1), pose.R(2, 2)) * deg,
                        -std::asin(pose.R(2, 0)) * deg,
                        std::atan2(pose.R(1, 0), pose.R(0, 0)) * deg};
    obj.path = {};
    obj.movable = false;
  }
  auto fresh_world = test::makeWorld(still);
  LightTransport fresh(*fresh_world);
  showLitFrames(*fresh_world, fresh);
  fresh_world->setTime(e.start);  // no paths: time changes nothing
  auto expected = fresh.signal(e);
  EXPECT_TRUE(expected);
  return expected ? *expected : cv::Mat();
}

void expectSameSignal(const cv::Mat& cached, const cv::Mat& expected, const std::string& what) {
  double worst = 0, peak = 0;
  cv::minMaxLoc(cv::abs(cached - expected), nullptr, &worst);
  cv::minMaxLoc(expected, nullptr, &peak);
  EXPECT_LE(worst, 1e-4 * peak) << what;
}

TEST(LightTransport, CachedUpdatesAfterMotionEqualAFreshComputation) {
  Office moving;
  showLitFrames(*moving.world, *moving.light);
  ASSERT_TRUE(moving.light->signal(moving.inSlot(1, 1)));  // builds the cache at t ~ 0
  ASSERT_TRUE(
      moving.world->moveObject("board", poseFromPlacement({1300, 2850, 750}, {-20, 0, 10})));
  const std::int64_t frame = 200;  // 3.3 s in: the person has walked to the east side
  for (int cam = 0; cam < 2; ++cam) {
    const Exposure e = moving.inSlot(frame, 1, Nanos(50'000), Nanos(500'000), cam);
    auto cached = moving.light->signal(e);
    ASSERT_TRUE(cached);
    expectSameSignal(*cached, freshSignal(*moving.world, e), "camera " + std::to_string(cam));
    EXPECT_GT(moving.light->lastRecomputed(cam), 0u);
  }
}

TEST(LightTransport, ObjectsJoinAndLeaveTheStaticLayerAsTheyRestAndMove) {
  // The person walks every frame; the board rests, joins the static layer after a few updates,
  // is moved (and leaves it), then rests again. Every step must equal a fresh computation.
  Office moving;
  showLitFrames(*moving.world, *moving.light);
  const int cam = 0;
  auto at = [&](std::int64_t frame) {
    return moving.inSlot(frame, 1, Nanos(50'000), Nanos(500'000), cam);
  };
  ASSERT_TRUE(moving.light->signal(at(1)));
  const std::size_t first = moving.light->cacheRebuilds(cam);
  std::int64_t frame = 2;
  auto check = [&](const std::string& what) {
    auto cached = moving.light->signal(at(frame));
    ASSERT_TRUE(cached);
    expectSameSignal(*cached, freshSignal(*moving.world, at(frame)),
                     what + " (frame " + std::to_string(frame) + ")");
  };
  for (; frame < 8; ++frame) check("walking, board at rest");
  // The board, still since the start, joined the static layer: one rebuild.
  EXPECT_EQ(moving.light->cacheRebuilds(cam), first + 1);
  ASSERT_TRUE(
      moving.world->moveObject("board", poseFromPlacement({1300, 2850, 750}, {-20, 0, 10})));
  check("board just moved");
  EXPECT_EQ(moving.light->cacheRebuilds(cam), first + 2);  // it left the static layer
  for (++frame; frame < 14; ++frame) check("walking, board at rest again");
  EXPECT_EQ(moving.light->cacheRebuilds(cam), first + 3);
}

TEST(LightTransport, SameSeedSameImageOtherSeedOtherNoise) {
  Installation inst = test::officeInstallation();
  auto run = [](Installation i) {
    auto w = test::makeWorld(std::move(i));
    LightTransport l(*w);
    for (int j = 0; j < w->projectorCount(); ++j)
      EXPECT_TRUE(l.show(j, 0, test::uniformFrame(w->projector(j).model.size, kAllSlots)));
    const Exposure e{1, w->clock().slotStart(10, 2) + Nanos(40'000), Nanos(500'000)};
    auto img = l.capture(e);
    EXPECT_TRUE(img);
    return *img;
  };
  const cv::Mat a = run(inst), b = run(inst);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  inst.seed = 7;
  const cv::Mat c = run(inst);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  // Noise, not a different scene: the mean level hardly changes.
  EXPECT_NEAR(cv::mean(a)[0], cv::mean(c)[0], 0.5);
}

TEST(LightTransport, ShotNoiseVarianceFollowsTheMean) {
  // A flat signal through the sensor: variance of Poisson electrons = mean (gain maps electrons
  // 1:1 onto 16-bit levels when full_well = 65535).
  CameraSensorSpec s = test::idealSensor(16);
  s.shot_noise = true;
  s.full_well_e = 65535;
  cv::Mat flat(200, 200, CV_32F, cv::Scalar(400.0));
  cv::Mat img = readOutSensor(s, flat, 99);
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_NEAR(mean[0], 400, 1.0);
  EXPECT_NEAR(sd[0] * sd[0], 400, 20);
  s.read_noise_e = 10;
  img = readOutSensor(s, flat, 99);
  cv::meanStdDev(img, mean, sd);
  EXPECT_NEAR(sd[0] * sd[0], 500, 25);
  // Gamma: level = (signal / full scale)^(1/gamma).
  s = test::idealSensor(8);
  s.gamma = 2.2;
  EXPECT_NEAR(expectedLevel(s, 0.25 * s.full_well_e), 255 * std::pow(0.25, 1 / 2.2), 1e-9);
}

TEST(LightTransport, EyeSeesPatternAndComplementAsFlatLight) {
  Office o;
  const int j = o.proj("wall_north");
  const cv::Size size = o.world->projector(j).model.size;
  // Slot 0: vertical bars; slot 1: their complement. Against: slot 0 all on, slot 1 off.
  cv::Mat bars(size, CV_32SC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) bars.at<int>(y, x) = (x / 16) % 2 ? 0b01 : 0b10;
  ASSERT_TRUE(o.light->show(j, 10, bars));
  ASSERT_TRUE(o.light->show(j, 11, test::uniformFrame(size, 0b01)));
  const EyeView eye = eyeLookingAt({1524, 600, 1650}, {1524, 3048, 1200}, {160, 120}, 60);
  const auto& clock = o.world->clock();
  const cv::Mat a = o.light->eyeImage(eye, clock.frameStart(10) + Nanos(1000));
  const cv::Mat b = o.light->eyeImage(eye, clock.frameStart(11) + Nanos(1000));
  double worst = 0, peak = 0;
  cv::minMaxLoc(cv::abs(a - b), nullptr, &worst);
  cv::minMaxLoc(b, nullptr, &peak);
  EXPECT_LE(worst, 1e-6 * peak);
  EXPECT_GT(peak, 2 * o.world->installation().ambient);  // above ambient x albedo: the display
  // A camera exposed in slot 0 does see the bars.
  const cv::Mat cam_bars = o.shot(o.inSlot(10, 0));
  const cv::Mat cam_flat = o.shot(o.inSlot(11, 0));
  EXPECT_GT(cv::norm(cam_bars, cam_flat, cv::NORM_L1), 1e6);
}

}  // namespace
}  // namespace procam::hw::sim
