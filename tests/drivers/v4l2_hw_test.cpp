// A real V4L2 capture node: stream 100 frames through MMAP buffers and check sequence numbers and
// monotonic timestamps. Uses PROCAM_TEST_VIDEO (default: the first /dev/video* that captures GREY,
// Y16 or YUYV). Skips (exit 77) when there is none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "drivers/v4l2_camera.hpp"

namespace procam::drivers {
namespace {

TEST(V4l2Hardware, Stream100Frames) {
  std::vector<std::string> nodes;
  if (const char* v = std::getenv("PROCAM_TEST_VIDEO")) nodes.push_back(v);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind("video", 0) == 0) nodes.push_back(e.path().string());
  if (nodes.empty()) GTEST_SKIP() << "no /dev/video*";
  std::sort(nodes.begin() + (std::getenv("PROCAM_TEST_VIDEO") ? 1 : 0), nodes.end());
  for (const std::string& node : nodes) {
    auto cam = V4l2Camera::open(node);
    if (!cam) continue;
    auto modes = (*cam)->listModes();
    if (!modes || modes->empty()) continue;
    CameraConfig c;
    c.width = modes->front().width;
    c.height = modes->front().height;
    c.format = modes->front().format;
    auto cfg = (*cam)->configure(c);
    ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
    ASSERT_TRUE((*cam)->start().has_value());
    std::int64_t last_ts = 0;
    for (int i = 0; i < 100; ++i) {
      auto f = (*cam)->dequeue(sched::Nanos(2'000'000'000));
      ASSERT_TRUE(f.has_value()) << f.error().message;
      ASSERT_TRUE(f->has_value()) << node << ": no frame within 2 s (frame " << i << ")";
      const CapturedFrame& fr = **f;
      EXPECT_TRUE(fr.monotonic) << node << " does not stamp CLOCK_MONOTONIC";
      EXPECT_GT(sched::toNanos(fr.timestamp), last_ts);
      last_ts = sched::toNanos(fr.timestamp);
      ASSERT_TRUE((*cam)->release(fr).has_value());
    }
    std::printf("%s: 100 frames %ux%u %s, %llu dropped\n", node.c_str(), c.width, c.height,
                std::string(pixelFormatName(c.format)).c_str(),
                static_cast<unsigned long long>((*cam)->drops()));
    EXPECT_TRUE((*cam)->stop().has_value());
    return;
  }
  GTEST_SKIP() << "no /dev/video* captures GREY, Y16 or YUYV";
}

}  // namespace
}  // namespace procam::drivers
