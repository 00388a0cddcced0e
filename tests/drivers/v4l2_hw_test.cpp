// A real V4L2 capture node: stream 100 frames through MMAP buffers; the driver's sequence numbers
// must be continuous (each frame one more than the last, no gap the driver reports as dropped),
// and the timestamps monotonic and rising. Uses PROCAM_TEST_VIDEO (a node the tester says is
// there: any failure with it, its absence included, fails) or else the first /dev/video* that
// captures GREY, Y16 or YUYV. Skips (exit 77) only when no such node exists; a node that exists
// but cannot be opened or queried fails the test, as does a capture node that fails to stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "drivers/v4l2_camera.hpp"

namespace procam::drivers {
namespace {

// The node's first mode procam can capture, nullopt when it has none (a metadata node, or a
// camera in other formats only: not the device this test needs). Failing to open or query a
// node that exists is a failure of the test, recorded here.
std::optional<std::pair<std::unique_ptr<V4l2Camera>, CameraMode>> captureNode(
    const std::string& node) {
  auto cam = V4l2Camera::open(node);
  if (!cam) {
    // Gone between listing /dev and opening it (an unplug): absent, not broken.
    if (cam.error().code == ErrorCode::NotFound && !std::filesystem::exists(node))
      return std::nullopt;
    ADD_FAILURE() << node << " exists but does not open: " << cam.error().message;
    return std::nullopt;
  }
  auto id = (*cam)->identity();
  if (!id) {
    ADD_FAILURE() << node << ": QUERYCAP failed: " << id.error().message;
    return std::nullopt;
  }
  auto modes = (*cam)->listModes();
  if (!modes) {
    ADD_FAILURE() << node << " (" << *id << "): listing modes failed: " << modes.error().message;
    return std::nullopt;
  }
  if (modes->empty()) return std::nullopt;
  std::printf("%s: %s\n", node.c_str(), id->c_str());
  return std::pair{std::move(*cam), modes->front()};
}

void streamAndCheck(const std::string& node, V4l2Camera& cam, const CameraMode& mode) {
  CameraConfig c;
  c.width = mode.width;
  c.height = mode.height;
  c.format = mode.format;
  auto cfg = cam.configure(c);
  ASSERT_TRUE(cfg.has_value()) << node << ": " << cfg.error().message;
  auto started = cam.start();
  ASSERT_TRUE(started.has_value()) << node << ": " << started.error().message;
  constexpr int kFrames = 100;
  std::uint32_t first_sequence = 0;
  std::int64_t last_ts = 0;
  for (int i = 0; i < kFrames; ++i) {
    auto f = cam.dequeue(sched::Nanos(2'000'000'000));
    ASSERT_TRUE(f.has_value()) << node << ": " << f.error().message;
    ASSERT_TRUE(f->has_value()) << node << ": no frame within 2 s (frame " << i << ")";
    const CapturedFrame& fr = **f;
    if (i == 0) first_sequence = fr.sequence;
    // The test holds each buffer only to read its header, so a gap is the driver's or the
    // sensor's loss, not ours: continuity is what the driver promises.
    EXPECT_EQ(fr.sequence, first_sequence + static_cast<std::uint32_t>(i))
        << node << ": frame " << i << " (sequence gap, " << fr.dropped_before
        << " reported dropped)";
    EXPECT_EQ(fr.dropped_before, 0u) << node << ": frame " << i;
    EXPECT_FALSE(fr.corrupt) << node << ": frame " << i << " flagged V4L2_BUF_FLAG_ERROR";
    EXPECT_EQ(fr.width, c.width);
    EXPECT_EQ(fr.height, c.height);
    EXPECT_GE(fr.data.size(), std::size_t{fr.stride} * fr.height) << node << ": short buffer";
    EXPECT_TRUE(fr.monotonic) << node << " does not stamp CLOCK_MONOTONIC";
    EXPECT_GT(sched::toNanos(fr.timestamp), last_ts) << node << ": frame " << i;
    last_ts = sched::toNanos(fr.timestamp);
    auto released = cam.release(fr);
    ASSERT_TRUE(released.has_value()) << node << ": " << released.error().message;
  }
  EXPECT_EQ(cam.drops(), 0u) << node;
  std::printf("%s: %d frames %ux%u %s, sequence %u-%u, %llu dropped\n", node.c_str(), kFrames,
              c.width, c.height, std::string(pixelFormatName(c.format)).c_str(), first_sequence,
              first_sequence + kFrames - 1, static_cast<unsigned long long>(cam.drops()));
  auto stopped = cam.stop();
  EXPECT_TRUE(stopped.has_value()) << node << ": " << stopped.error().message;
}

TEST(V4l2Hardware, Stream100FramesWithContinuousSequenceNumbers) {
  if (const char* v = std::getenv("PROCAM_TEST_VIDEO")) {
    auto found = captureNode(v);
    ASSERT_TRUE(found.has_value())
        << "PROCAM_TEST_VIDEO=" << v << ": not a node that captures GREY, Y16 or YUYV";
    streamAndCheck(v, *found->first, found->second);
    return;
  }
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind("video", 0) == 0) nodes.push_back(e.path().string());
  std::sort(nodes.begin(), nodes.end());
  for (const std::string& node : nodes) {
    auto found = captureNode(node);
    if (!found) continue;
    streamAndCheck(node, *found->first, found->second);
    return;
  }
  // A node that exists but failed above has already failed the test; skipping then would hide
  // it (gtest reports a failed test as failed even after a skip, but say which it is).
  if (::testing::Test::HasFailure()) return;
  GTEST_SKIP() << (nodes.empty() ? "no /dev/video*" : "no /dev/video* captures GREY, Y16 or YUYV");
}

}  // namespace
}  // namespace procam::drivers
