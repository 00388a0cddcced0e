// A real camera through libcamera 0.0.3: stream 100 frames, completions handed from libcamera's
// thread to ours. Skips (exit 77) when libcamera sees no camera.
#include <gtest/gtest.h>

#include "drivers/libcamera_camera.hpp"

namespace procam::drivers {
namespace {

TEST(LibcameraHardware, Stream100Frames) {
  auto list = listLibcameraCameras();
  if (!list) GTEST_SKIP() << list.error().message;
  if (list->empty()) GTEST_SKIP() << "libcamera sees no camera";
  auto cam = LibcameraCamera::open(list->front().id);
  ASSERT_TRUE(cam.has_value()) << cam.error().message;
  auto modes = (*cam)->listModes();
  ASSERT_TRUE(modes.has_value()) << modes.error().message;
  if (modes->empty()) GTEST_SKIP() << list->front().id << " offers no GREY (R8) or YUYV mode";
  CameraConfig c;
  c.width = modes->front().width;
  c.height = modes->front().height;
  c.format = modes->front().format;
  auto cfg = (*cam)->configure(c);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  ASSERT_TRUE((*cam)->start().has_value());
  std::int64_t last = 0;
  for (int i = 0; i < 100; ++i) {
    auto f = (*cam)->dequeue(sched::Nanos(2'000'000'000));
    ASSERT_TRUE(f.has_value()) << f.error().message;
    ASSERT_TRUE(f->has_value()) << "no frame within 2 s (frame " << i << ")";
    EXPECT_GT(sched::toNanos((*f)->timestamp), last);
    last = sched::toNanos((*f)->timestamp);
    ASSERT_TRUE((*cam)->release(**f).has_value());
  }
  std::printf("%s: 100 frames, %llu dropped\n", (*cam)->describe().c_str(),
              static_cast<unsigned long long>((*cam)->drops()));
  EXPECT_TRUE((*cam)->stop().has_value());
}

}  // namespace
}  // namespace procam::drivers
