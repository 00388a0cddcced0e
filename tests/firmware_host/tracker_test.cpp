// The tracker sources without a network: the datagram format (against the byte-by-byte example
// of docs/tracker.md), stereo eyes from a head pose, the fixed and the walking viewer, the path
// file of track-send, and the constant-velocity predictor against paths whose truth is known in
// closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "firmware_host/sim_unit/tracker_walking.hpp"
#include "firmware_host/tracker/tracker_datagram.hpp"
#include "firmware_host/tracker/tracker_fixed.hpp"
#include "firmware_host/tracker/tracker_path.hpp"
#include "firmware_host/tracker/tracker_predictor.hpp"
#include "firmware_host/tracker/tracker_stereo.hpp"
#include "hw/sim/installation.hpp"
#include "tests/firmware_host/tracker_test_support.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::unit {
namespace {

using test::hexOf;

TEST(TrackerDatagram, EncodesTheDocumentedExampleByteForByte) {
  // docs/tracker.md, "Example": a mono eye at (1500, 500, 1650) mm, sequence 7, unit clock
  // 12.5 s. The hex there was written from the layout table, not from this encoder.
  TrackerDatagram d;
  d.sequence = 7;
  d.timestamp_ns = 12'500'000'000;
  d.a = {1500.0, 500.0, 1650.0};
  EXPECT_EQ(hexOf(encodeTrackerDatagram(d)),
            "5043544b"
            "01"
            "00"
            "0000"
            "07000000"
            "00000000"
            "00dd0ee902000000"
            "0000000000709740"
            "0000000000407f40"
            "0000000000c89940"
            "0000000000000000"
            "0000000000000000"
            "0000000000000000");
}

TEST(TrackerDatagram, DecodesTheDocumentedStereoExample) {
  // docs/tracker.md, the kind-2 example (written with Python's struct.pack).
  const std::string hex =
      "5043544b0102010"
      "0d204000000000000fbffffffffffffff0000000000709740"
      "0000000000407f400000000000c899400000000000804f40182d4454fb21f93f0000000000000000";
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    bytes.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  auto d = decodeTrackerDatagram(bytes);
  ASSERT_TRUE(d) << d.error();
  EXPECT_EQ(d->payload, TrackerPayload::kHeadIpdYaw);
  EXPECT_TRUE(d->sender_clock);
  EXPECT_EQ(d->sequence, 1234u);
  EXPECT_EQ(d->timestamp_ns, -5);
  EXPECT_EQ(d->a, cv::Vec3d(1500, 500, 1650));
  EXPECT_EQ(d->b, cv::Vec3d(63, std::numbers::pi / 2, 0));
  std::array<cv::Vec3d, 2> eyes;
  ASSERT_EQ(datagramEyes(*d, eyes), 2);
  // Facing +y: the right eye is on the +x side.
  EXPECT_NEAR(cv::norm(eyes[1] - cv::Vec3d(1531.5, 500, 1650)), 0.0, 1e-9);
}

TEST(TrackerDatagram, RoundTripsEveryKind) {
  for (auto kind : {TrackerPayload::kMono, TrackerPayload::kTwoEyes, TrackerPayload::kHeadIpdYaw}) {
    TrackerDatagram d;
    d.sequence = 0xFFFFFFFEu;
    d.timestamp_ns = -5;  // the sender's clock may be anywhere
    d.sender_clock = true;
    d.payload = kind;
    d.a = {100.25, -200.5, 1700.125};
    d.b = kind == TrackerPayload::kTwoEyes      ? cv::Vec3d(163.25, -200.5, 1700.125)
          : kind == TrackerPayload::kHeadIpdYaw ? cv::Vec3d(64.0, -2.5, 0.0)
                                                : cv::Vec3d(0, 0, 0);
    auto back = decodeTrackerDatagram(encodeTrackerDatagram(d));
    ASSERT_TRUE(back) << back.error();
    EXPECT_EQ(back->sequence, d.sequence);
    EXPECT_EQ(back->timestamp_ns, d.timestamp_ns);
    EXPECT_TRUE(back->sender_clock);
    EXPECT_EQ(back->payload, kind);
    EXPECT_EQ(back->a, d.a);
    EXPECT_EQ(back->b, d.b);
  }
}

TEST(TrackerDatagram, RefusesEachBadFieldNamingIt) {
  TrackerDatagram good;
  good.a = {1000, 1000, 1600};
  auto bytes = encodeTrackerDatagram(good);
  ASSERT_TRUE(decodeTrackerDatagram(bytes));
  const auto refusal = [&](auto edit) {
    auto b = bytes;
    edit(b);
    auto r = decodeTrackerDatagram(b);
    return r ? std::string("accepted") : r.error();
  };
  EXPECT_EQ(decodeTrackerDatagram(std::span(bytes).first(71)).error(),
            "length 71 bytes: expected 72");
  EXPECT_NE(refusal([](auto& b) { b[0] = 'X'; }).find("field 'magic'"), std::string::npos);
  EXPECT_EQ(refusal([](auto& b) { b[4] = 2; }), "field 'version': value 2: expected 1");
  EXPECT_NE(refusal([](auto& b) { b[5] = 3; }).find("field 'kind': value 3"), std::string::npos);
  EXPECT_NE(refusal([](auto& b) { b[7] = 1; }).find("field 'flags': value 256"), std::string::npos);
  TrackerDatagram nan = good;
  nan.a[1] = std::nan("");
  EXPECT_NE(decodeTrackerDatagram(encodeTrackerDatagram(nan)).error().find("field 'eye'"),
            std::string::npos);
  TrackerDatagram metres = good;  // a sender in metres would be inside; one in um is absurd
  metres.a = {1.0e6, 1.0e6, 1.6e6};
  EXPECT_NE(decodeTrackerDatagram(encodeTrackerDatagram(metres)).error().find("expected inside"),
            std::string::npos);
  TrackerDatagram cm_ipd = good;  // IPD given in tenths of a mm
  cm_ipd.payload = TrackerPayload::kHeadIpdYaw;
  cm_ipd.b = {630, 0, 0};
  EXPECT_EQ(decodeTrackerDatagram(encodeTrackerDatagram(cm_ipd)).error(),
            "field 'ipd': value 630 mm: expected 40 to 90 mm");
  TrackerDatagram same_eye = good;
  same_eye.payload = TrackerPayload::kTwoEyes;
  same_eye.b = good.a;
  EXPECT_NE(decodeTrackerDatagram(encodeTrackerDatagram(same_eye)).error().find("eye separation"),
            std::string::npos);
}

TEST(TrackerStereo, EyesAreIpdApartAcrossTheGazeAndLevel) {
  const cv::Vec3d head(1000, 2000, 1600);
  // Looking along +x with z up, the right hand is -y.
  auto e = eyesFromHead(head, 64.0, 0.0);
  EXPECT_NEAR(cv::norm(e[0] - cv::Vec3d(1000, 2032, 1600)), 0.0, 1e-9);
  EXPECT_NEAR(cv::norm(e[1] - cv::Vec3d(1000, 1968, 1600)), 0.0, 1e-9);
  // Looking along +y, the right hand is +x.
  e = eyesFromHead(head, 64.0, std::numbers::pi / 2);
  EXPECT_NEAR(cv::norm(e[1] - cv::Vec3d(1032, 2000, 1600)), 0.0, 1e-9);
  for (double yaw = -7.0; yaw < 7.0; yaw += 0.37) {
    e = eyesFromHead(head, 63.0, yaw);
    EXPECT_NEAR(cv::norm(e[1] - e[0]), 63.0, 1e-9);
    EXPECT_NEAR(cv::norm((e[0] + e[1]) * 0.5 - head), 0.0, 1e-9);
    EXPECT_EQ(e[0][2], head[2]);
    // Perpendicular to the gaze.
    EXPECT_NEAR((e[1] - e[0]).dot(cv::Vec3d(std::cos(yaw), std::sin(yaw), 0)), 0.0, 1e-9);
  }
}

TEST(FixedTracker, TakesTheUnitDescriptionsViewerPositionInMillimetres) {
  auto unit = hw::loadUnitFile((test::sourceDir() / "hw/units/default.yaml").string());
  ASSERT_TRUE(unit) << unit.error();
  auto fixed = FixedTracker::fromUnit(*unit);
  ASSERT_TRUE(fixed) << fixed.error();
  auto e = fixed->eyeAt(sched::atNanos(123'000'000));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->count, 1);
  // default.yaml: viewer.position_m [1.5, 1.5, 1.2].
  EXPECT_NEAR(cv::norm(e->eye_mm[0] - cv::Vec3d(1500, 1500, 1200)), 0.0, 1e-9);
  EXPECT_EQ(e->measured_at, sched::atNanos(123'000'000));
  EXPECT_FALSE(e->stale);
  EXPECT_FALSE(e->predicted);

  auto stereo = FixedTracker::fromUnit(*unit, 64.0, std::numbers::pi / 2);
  ASSERT_TRUE(stereo);
  auto s = stereo->eyeAt(sched::atNanos(0));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->count, 2);
  EXPECT_NEAR(cv::norm(s->eye_mm[1] - cv::Vec3d(1532, 1500, 1200)), 0.0, 1e-9);

  auto bad = FixedTracker::fromUnit(*unit, 0.063);  // metres, not mm
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("default.yaml: key 'viewer.position_m': fixed viewer: ipd 0.063"),
            std::string::npos)
      << bad.error();
}

TEST(WalkingViewerTracker, FollowsTheOfficesViewerPath) {
  auto inst = hw::sim::loadInstallationFile(
      (test::sourceDir() / "hw/installations/office1998.yaml").string());
  ASSERT_TRUE(inst) << inst.error();
  auto world = hw::sim::OfficeWorld::create(std::move(*inst));
  ASSERT_TRUE(world) << world.error();
  auto walker = WalkingViewerTracker::create(**world);
  ASSERT_TRUE(walker) << walker.error();
  // office1998.yaml: (800, 500, 1650) at 0 s, (2250, 500, 1650) at 5 s, back at 10 s, looped.
  const auto at = [&](double t_s) {
    auto e = walker->eyeAt(sched::atNanos(std::llround(t_s * 1e9)));
    EXPECT_TRUE(e);
    return e ? e->eye_mm[0] : cv::Vec3d();
  };
  EXPECT_NEAR(cv::norm(at(0.0) - cv::Vec3d(800, 500, 1650)), 0.0, 1e-6);
  EXPECT_NEAR(cv::norm(at(2.5) - cv::Vec3d(1525, 500, 1650)), 0.0, 1e-6);
  EXPECT_NEAR(cv::norm(at(5.0) - cv::Vec3d(2250, 500, 1650)), 0.0, 1e-6);
  EXPECT_NEAR(cv::norm(at(8.0) - cv::Vec3d(1380, 500, 1650)), 0.0, 1e-6);
  EXPECT_NEAR(cv::norm(at(12.5) - cv::Vec3d(1525, 500, 1650)), 0.0, 1e-6);

  // Stereo: facing the direction of travel, so the left eye is on the +y side going east (+x)
  // and on the -y side coming back.
  auto stereo = WalkingViewerTracker::create(**world, 64.0);
  ASSERT_TRUE(stereo);
  auto east = stereo->eyeAt(sched::atNanos(2'500'000'000));
  ASSERT_TRUE(east);
  ASSERT_EQ(east->count, 2);
  EXPECT_NEAR(cv::norm(east->eye_mm[0] - cv::Vec3d(1525, 532, 1650)), 0.0, 1e-6);
  auto west = stereo->eyeAt(sched::atNanos(7'500'000'000));
  ASSERT_TRUE(west);
  EXPECT_NEAR(cv::norm(west->eye_mm[0] - cv::Vec3d(1525, 468, 1650)), 0.0, 1e-6);
  EXPECT_FALSE(WalkingViewerTracker::create(**world, 630.0));
}

TEST(TrackerPath, ParsesInterpolatesAndRefusesWithTheLine) {
  auto p = parseTrackerPath("# t x y z\n0 0 0 1600\n\n1.0 1000 0 1600  # east\n", "p.txt");
  ASSERT_TRUE(p) << p.error();
  ASSERT_EQ(p->points.size(), 2u);
  EXPECT_DOUBLE_EQ(p->durationS(), 1.0);
  EXPECT_NEAR(cv::norm(p->at(0.25).eye_mm[0] - cv::Vec3d(250, 0, 1600)), 0.0, 1e-9);
  auto two = parseTrackerPath("0 0 0 1600 63 0 1600\n", "two.txt");
  ASSERT_TRUE(two);
  EXPECT_EQ(two->points[0].count, 2);
  EXPECT_EQ(parseTrackerPath("0 0 0 1600\n0 1 1 1600\n", "p.txt").error(),
            "p.txt:2: time 0.000000 s: expected >= 0 and after the line before");
  EXPECT_EQ(parseTrackerPath("0 0 0\n", "p.txt").error(),
            "p.txt:1: line '0 0 0': expected 't_s x y z' or 't_s x y z x2 y2 z2' (seconds, mm)");
  EXPECT_FALSE(parseTrackerPath("0 0 zero 1600\n", "p.txt"));
}

// Constant velocity: the model is exact, so the prediction is exact to rounding at any lead
// within max_lead, 100 ms included (docs/tracker.md: < 1e-6 mm at every lead up to 100 ms).
TEST(ConstantVelocityPredictor, IsExactOnAConstantVelocityPath) {
  ConstantVelocityPredictor p;
  const cv::Vec3d x0(500, 800, 1650), v(1200, -700, 30);  // mm/s
  const std::int64_t step = 8'333'333;                    // 120 Hz
  for (int k = 0; k < 40; ++k) {
    const double t = static_cast<double>(k * step) * 1e-9;
    p.add({sched::atNanos(k * step), {x0 + v * t, x0 + v * t}, 1});
  }
  const std::int64_t newest = 39 * step;
  for (std::int64_t lead_ms : {0, 5, 20, 40, 99, 100}) {
    const std::int64_t t = newest + lead_ms * 1'000'000;
    auto e = p.at(sched::atNanos(t));
    ASSERT_TRUE(e);
    EXPECT_TRUE(e->predicted);
    EXPECT_FALSE(e->stale);
    EXPECT_EQ(e->measured_at, sched::atNanos(newest));
    EXPECT_LT(cv::norm(e->eye_mm[0] - (x0 + v * (static_cast<double>(t) * 1e-9))), 1e-6)
        << "lead " << lead_ms << " ms";
  }
}

TEST(ConstantVelocityPredictor, HoldsAndMarksStaleBeyondMaxLead) {
  ConstantVelocityPredictor p;  // max_lead 100 ms
  EXPECT_FALSE(p.at(sched::atNanos(0)));
  p.add({sched::atNanos(0), {cv::Vec3d(0, 0, 1600), {}}, 1});
  auto one = p.at(sched::atNanos(50'000'000));
  ASSERT_TRUE(one);
  EXPECT_FALSE(one->predicted);  // one sample has no velocity
  EXPECT_FALSE(one->stale);
  p.add({sched::atNanos(10'000'000), {cv::Vec3d(10, 0, 1600), {}}, 1});  // 1 m/s
  auto ahead = p.at(sched::atNanos(110'000'000));                        // lead exactly 100 ms
  ASSERT_TRUE(ahead);
  EXPECT_TRUE(ahead->predicted);
  EXPECT_NEAR(ahead->eye_mm[0][0], 110.0, 1e-9);
  auto stale = p.at(sched::atNanos(110'000'001));
  ASSERT_TRUE(stale);
  EXPECT_TRUE(stale->stale);
  EXPECT_FALSE(stale->predicted);
  EXPECT_EQ(stale->eye_mm[0], cv::Vec3d(10, 0, 1600));  // held, not extrapolated
}

}  // namespace
}  // namespace procam::unit
