// The real V4L2 camera code against the ioctl-level simulated node: MMAP buffers reused without a
// copy, formats, controls, timestamp flags, sequence gaps as drops.
#include <gtest/gtest.h>

#include <linux/videodev2.h>

#include "drivers/v4l2_camera.hpp"
#include "hw/sim/sim_v4l2_device.hpp"

namespace procam::drivers {
namespace {

using hw::sim::SimFrame;
using hw::sim::SimV4l2Device;

constexpr std::uint32_t kSoe = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
constexpr std::uint32_t kEof = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;

CameraConfig grey(int buffers = 4) {
  CameraConfig c;
  c.width = 640;
  c.height = 480;
  c.format = PixelFormat::Grey;
  c.buffers = buffers;
  return c;
}

TEST(V4l2Camera, ListsModesItKnows) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  auto modes = cam.listModes();
  ASSERT_TRUE(modes.has_value()) << modes.error().message;
  ASSERT_EQ(modes->size(), 4u);
  EXPECT_EQ((*modes)[0].format, PixelFormat::Grey);
  EXPECT_EQ((*modes)[0].max_fps, 120);
  EXPECT_EQ((*modes)[1].width, 1280u);  // GREY's second size comes with GREY
  EXPECT_EQ((*modes)[2].format, PixelFormat::Y16);
  EXPECT_EQ((*modes)[3].format, PixelFormat::Yuyv);
  EXPECT_EQ(cam.identity().value(), "procam-sim: simulated camera");
}

TEST(V4l2Camera, StreamsIntoMappedBuffersWithoutCopy) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  ASSERT_TRUE(cam.configure(grey()).has_value());
  EXPECT_EQ(dev.mappings(), 4);
  ASSERT_TRUE(cam.start().has_value());
  EXPECT_EQ(dev.queued(), 4u);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(dev.emitFrame(SimFrame{1'000'000'000LL + i * 16'666'000LL, kSoe, false, {}}));
    auto f = cam.dequeue(sched::Nanos(1'000'000));
    ASSERT_TRUE(f.has_value()) << f.error().message;
    ASSERT_TRUE(f->has_value());
    const CapturedFrame& fr = **f;
    EXPECT_EQ(fr.sequence, static_cast<std::uint32_t>(i));
    EXPECT_EQ(fr.dropped_before, 0u);
    EXPECT_TRUE(fr.monotonic);
    EXPECT_EQ(fr.source, TimestampSource::StartOfExposure);
    // Microsecond timestamps (timeval): 16,666 us steps.
    EXPECT_EQ(sched::toNanos(fr.timestamp), 1'000'000'000LL + i * 16'666'000LL);
    EXPECT_EQ(fr.data.size(), 640u * 480u);
    EXPECT_EQ(fr.stride, 640u);
    EXPECT_EQ(fr.data[0], static_cast<std::uint8_t>(i));
    EXPECT_EQ(fr.data[7], static_cast<std::uint8_t>(i + 7));
    // The frame is the device's own buffer memory.
    EXPECT_EQ(fr.data.data(), dev.bufferMemory(static_cast<std::uint32_t>(fr.buffer)));
    ASSERT_TRUE(cam.release(fr).has_value());
  }
  auto none = cam.dequeue(sched::Nanos(0));
  ASSERT_TRUE(none.has_value());
  EXPECT_FALSE(none->has_value());
  ASSERT_TRUE(cam.stop().has_value());
  EXPECT_FALSE(dev.streaming());
}

TEST(V4l2Camera, SequenceGapsAreDrops) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  ASSERT_TRUE(cam.configure(grey(2)).has_value());
  ASSERT_TRUE(cam.start().has_value());
  // Two buffers: the third and fourth frames find none and are lost in the device.
  EXPECT_TRUE(dev.emitFrame(SimFrame{1000, kSoe, false, {}}));
  EXPECT_TRUE(dev.emitFrame(SimFrame{2000, kSoe, false, {}}));
  EXPECT_FALSE(dev.emitFrame(SimFrame{3000, kSoe, false, {}}));
  EXPECT_FALSE(dev.emitFrame(SimFrame{4000, kSoe, false, {}}));
  for (int i = 0; i < 2; ++i) {
    auto f = cam.dequeue(sched::Nanos(0));
    ASSERT_TRUE(f.has_value() && f->has_value());
    EXPECT_EQ((*f)->dropped_before, 0u);
    ASSERT_TRUE(cam.release(**f).has_value());
  }
  dev.loseFrames(3);  // and three more upstream of the driver
  ASSERT_TRUE(dev.emitFrame(SimFrame{9000, kSoe, false, {}}));
  auto f = cam.dequeue(sched::Nanos(0));
  ASSERT_TRUE(f.has_value() && f->has_value());
  EXPECT_EQ((*f)->sequence, 7u);
  EXPECT_EQ((*f)->dropped_before, 5u);
  EXPECT_EQ(cam.drops(), 5u);
}

TEST(V4l2Camera, TimestampFlagsAreHonoured) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  ASSERT_TRUE(cam.configure(grey()).has_value());
  ASSERT_TRUE(cam.start().has_value());
  dev.emitFrame(SimFrame{5000, kEof, false, {}});
  dev.emitFrame(SimFrame{6000, V4L2_BUF_FLAG_TIMESTAMP_COPY, false, {}});
  dev.emitFrame(SimFrame{7000, kSoe, true, {}});
  auto a = cam.dequeue(sched::Nanos(0)).value().value();
  EXPECT_EQ(a.source, TimestampSource::EndOfFrame);
  EXPECT_TRUE(a.monotonic);
  auto b = cam.dequeue(sched::Nanos(0)).value().value();
  EXPECT_FALSE(b.monotonic);  // a copied timestamp is not on the unit clock
  auto c = cam.dequeue(sched::Nanos(0)).value().value();
  EXPECT_TRUE(c.corrupt);
  EXPECT_EQ(cam.drops(), 1u);
}

TEST(V4l2Camera, Y16AndYuyvUseTwoBytesAPixel) {
  for (PixelFormat pf : {PixelFormat::Y16, PixelFormat::Yuyv}) {
    SimV4l2Device dev;
    V4l2Camera cam(dev.open());
    CameraConfig c = grey();
    c.format = pf;
    ASSERT_TRUE(cam.configure(c).has_value()) << pixelFormatName(pf);
    ASSERT_TRUE(cam.start().has_value());
    dev.emitFrame(SimFrame{1, kSoe, false, {}});
    auto f = cam.dequeue(sched::Nanos(0)).value().value();
    EXPECT_EQ(f.format, pf);
    EXPECT_EQ(f.stride, 1280u);
    EXPECT_EQ(f.data.size(), 1280u * 480u);
  }
}

TEST(V4l2Camera, FormatTheDeviceCannotDoIsNamed) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  CameraConfig c = grey();
  c.width = 800;
  c.height = 600;
  auto r = cam.configure(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(r.error().message.find("asked for 800x600 GREY, the device offers 640x480 GREY"),
            std::string::npos)
      << r.error().message;
}

TEST(V4l2Camera, ControlsExposureGainAndTrigger) {
  hw::sim::SimV4l2Config cfg;
  cfg.trigger_control = V4L2_CID_CAMERA_CLASS_BASE + 0x100;  // a "vendor" control
  SimV4l2Device dev(cfg);
  CameraConfig c = grey();
  c.exposure = sched::Nanos(600'000);
  c.gain = 12;
  c.external_trigger = true;
  {
    V4l2Camera plain(dev.open());
    auto r = plain.configure(c);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
    EXPECT_NE(r.error().message.find("no standard trigger control"), std::string::npos);
  }
  V4l2Camera cam(dev.open(), V4l2Options{cfg.trigger_control, 1, 0});
  auto r = cam.configure(c);
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_ABSOLUTE), 6);  // 100 us units
  EXPECT_EQ(dev.control(V4L2_CID_GAIN), 12);
  EXPECT_EQ(dev.control(cfg.trigger_control), 1);
}

TEST(V4l2Camera, ReleaseAfterStopIsHarmlessAndReconfigureFreesBuffers) {
  SimV4l2Device dev;
  V4l2Camera cam(dev.open());
  ASSERT_TRUE(cam.configure(grey()).has_value());
  ASSERT_TRUE(cam.start().has_value());
  dev.emitFrame(SimFrame{1, kSoe, false, {}});
  auto f = cam.dequeue(sched::Nanos(0)).value().value();
  ASSERT_TRUE(cam.stop().has_value());
  EXPECT_TRUE(cam.release(f).has_value());
  ASSERT_TRUE(cam.configure(grey(3)).has_value());
  EXPECT_EQ(dev.mappings(), 3);
}

}  // namespace
}  // namespace procam::drivers
