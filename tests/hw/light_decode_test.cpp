// A Gray-code sequence on the north-wall projector, captured through the simulated office with
// the shipped camera's noise, blur and 8-bit read-out, decodes (vision/decoder.hpp) back to the
// true projector columns at the lit pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/hw/office_fixtures.hpp"
#include "vision/decoder.hpp"

namespace procam::hw::sim {
namespace {

TEST(LightDecode, GrayCodeThroughTheOfficeDecodesToTheTrueColumns) {
  // The person stands still: a code set spans 22 frames, and a walking person smears the codes
  // (what the unit's change detection is for, not what this test checks).
  Installation inst = test::officeInstallation();
  for (auto& o : inst.objects)
    if (o.name == "person") {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  auto world = test::makeWorld(std::move(inst));
  LightTransport light(*world);
  const int j = world->projectorIndex("wall_north");
  const cv::Size size = world->projector(j).model.size;
  auto spec =
      vision::CodeSpec::make({.proj_width = size.width, .proj_height = size.height, .rows = false});
  ASSERT_TRUE(spec) << spec.error();
  auto frames = vision::parseLayout("white, black, cols", *spec);
  ASSERT_TRUE(frames) << frames.error();
  const auto planes = vision::renderSequence(*spec, *frames);

  // One plane a frame in slot 0, as a pattern slot; the camera exposes inside it.
  std::vector<cv::Mat> captures;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const std::int64_t frame = 10 + static_cast<std::int64_t>(i);
    const cv::Mat one[1] = {planes[i]};
    auto packed = packPlanes(one);
    ASSERT_TRUE(packed) << packed.error();
    ASSERT_TRUE(light.show(j, frame, *packed));
    const Exposure e{0, world->clock().slotStart(frame, 0) + sched::Nanos(80'000),
                     sched::Nanos(500'000)};
    auto img = light.capture(e);
    ASSERT_TRUE(img) << img.error();
    captures.push_back(*img);
  }
  // The shadow threshold suits this camera: white - black of the dim floor far from the
  // projector is ~20 levels against a noise of ~1 level; OpenCV's default 40 would refuse it.
  vision::DecodeOptions options;
  options.shadow_threshold = 10;
  auto maps = vision::decode(*spec, *frames, captures, options);
  ASSERT_TRUE(maps) << maps.error();

  const cv::Mat truth = light.trueProjectorPixels(0, j);
  int lit = 0, right = 0, wrong = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const float tx = truth.at<cv::Vec2f>(y, x)[0];
      if (std::isnan(tx)) continue;
      ++lit;
      const float col = maps->col.at<float>(y, x);
      if (!std::isnan(col) && std::abs(col - std::floor(tx + 0.5f)) <= 1.0f)
        ++right;
      else if (!std::isnan(col))
        ++wrong;
    }
  ASSERT_GT(lit, 50000);  // the north wall, desk and board fill much of the view
  const double fraction = static_cast<double>(right) / lit;
  EXPECT_GE(fraction, 0.99) << right << " of " << lit;
  // Where the decoder does give a column, it is the true one.
  EXPECT_LE(wrong, lit / 1000) << wrong << " wrong of " << lit;
}

}  // namespace
}  // namespace procam::hw::sim
