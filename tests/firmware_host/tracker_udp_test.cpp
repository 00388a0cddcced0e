// The UDP tracker over loopback with explicit timestamps (no timed assertions): well-formed
// datagrams are filed, every malformed kind is counted and refused, sequence gaps, reordering and
// restarts are told apart, the sender-clock offset is estimated, prediction meets the error bound
// derived in docs/tracker.md on a circle and beats holding the last sample, and stale answers
// are detected.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "firmware_host/tracker/tracker_udp.hpp"
#include "tests/firmware_host/tracker_test_support.hpp"

namespace procam::unit {
namespace {

constexpr std::int64_t kMs = 1'000'000;

std::unique_ptr<UdpTracker> openTracker(UdpTrackerConfig config = {}) {
  config.port = 0;  // a free port
  auto t = UdpTracker::open(config);
  if (!t) throw std::runtime_error(t.error());
  return std::move(*t);
}

std::array<std::uint8_t, kTrackerDatagramBytes> mono(std::uint32_t seq, std::int64_t t_ns,
                                                     const cv::Vec3d& p) {
  TrackerDatagram d;
  d.sequence = seq;
  d.timestamp_ns = t_ns;
  d.a = p;
  return encodeTrackerDatagram(d);
}

TEST(UdpTracker, ReceivesWellFormedDatagramsOverLoopback) {
  auto tracker = openTracker();
  EXPECT_GT(tracker->port(), 0);
  EXPECT_FALSE(tracker->eyeAt(sched::atNanos(0)));  // nothing yet: an error, not a guess
  test::LoopbackSender tx(tracker->port());
  ASSERT_TRUE(tx.send(mono(0, 1000 * kMs, {1000, 500, 1650})));
  ASSERT_TRUE(tx.send(mono(1, 1010 * kMs, {1010, 500, 1650})));
  auto n = tracker->poll(sched::atNanos(1012 * kMs));
  ASSERT_TRUE(n) << n.error();
  EXPECT_EQ(*n, 2);
  EXPECT_EQ(*tracker->poll(sched::atNanos(1013 * kMs)), 0);  // drained
  auto e = tracker->eyeAt(sched::atNanos(1030 * kMs));
  ASSERT_TRUE(e) << e.error();
  EXPECT_TRUE(e->predicted);
  EXPECT_EQ(e->measured_at, sched::atNanos(1010 * kMs));
  EXPECT_NEAR(cv::norm(e->eye_mm[0] - cv::Vec3d(1030, 500, 1650)), 0.0, 1e-9);  // 1 m/s along x
  EXPECT_EQ(tracker->stats().samples, 2);

  // Stereo kinds give two eyes.
  TrackerDatagram head;
  head.sequence = 2;
  head.timestamp_ns = 1020 * kMs;
  head.payload = TrackerPayload::kHeadIpdYaw;
  head.a = {1020, 500, 1650};
  head.b = {64, 0, 0};
  ASSERT_TRUE(tx.send(encodeTrackerDatagram(head)));
  ASSERT_EQ(*tracker->poll(sched::atNanos(1021 * kMs)), 1);
  auto s = tracker->eyeAt(sched::atNanos(1020 * kMs));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->count, 2);
  EXPECT_NEAR(cv::norm(s->eye_mm[0] - cv::Vec3d(1020, 532, 1650)), 0.0, 1e-9);
  EXPECT_NEAR(cv::norm(s->eye_mm[1] - cv::Vec3d(1020, 468, 1650)), 0.0, 1e-9);
}

TEST(UdpTracker, CountsAndRefusesMalformedOversizedAndOldVersionDatagrams) {
  auto tracker = openTracker();
  test::LoopbackSender tx(tracker->port());
  const auto good = mono(0, 100 * kMs, {1000, 500, 1650});
  std::vector<std::uint8_t> oversized(good.begin(), good.end());
  oversized.resize(400, 0xAB);
  auto old_version = good;
  old_version[4] = 0;
  auto next_version = good;
  next_version[4] = 2;
  auto foreign = good;
  foreign[0] = 'X';
  ASSERT_TRUE(tx.send(std::span(good).first(20)));  // short
  ASSERT_TRUE(tx.send(oversized));
  ASSERT_TRUE(tx.send(old_version));
  ASSERT_TRUE(tx.send(next_version));
  ASSERT_TRUE(tx.send(foreign));
  ASSERT_TRUE(tx.send(mono(0, 100 * kMs, {std::nan(""), 500, 1650})));
  ASSERT_TRUE(tx.send(mono(0, 100 * kMs, {1000, 500, 1.65e6})));  // absurd: 1.65 km up
  ASSERT_TRUE(tx.send(mono(0, 900 * kMs, {1000, 500, 1650})));    // stamped after its arrival
  EXPECT_EQ(*tracker->poll(sched::atNanos(101 * kMs)), 0);
  auto st = tracker->stats();
  EXPECT_EQ(st.malformed, 8);
  EXPECT_EQ(st.oversized, 1);
  EXPECT_EQ(st.bad_version, 2);
  EXPECT_EQ(st.samples, 0);
  EXPECT_NE(st.last_refusal.find("field 'timestamp'"), std::string::npos) << st.last_refusal;
  EXPECT_FALSE(tracker->eyeAt(sched::atNanos(101 * kMs)));
  // The stream goes on: the next good datagram is filed.
  ASSERT_TRUE(tx.send(good));
  EXPECT_EQ(*tracker->poll(sched::atNanos(102 * kMs)), 1);
  EXPECT_EQ(tracker->stats().samples, 1);
  // The oversized one was recognised by its full length, not by the truncated bytes.
  tracker->accept(std::span(oversized).first(kTrackerDatagramBytes + 1), oversized.size(),
                  sched::atNanos(103 * kMs));
  EXPECT_NE(tracker->stats().last_refusal.find("length 400 bytes: expected 72"), std::string::npos);
}

TEST(UdpTracker, TellsLostFromReorderedFromRestarted) {
  auto tracker = openTracker();
  const auto feed = [&](std::uint32_t seq, std::int64_t t_ms) {
    const auto b = mono(seq, t_ms * kMs, {1000, 500, 1650});
    return tracker->accept(b, b.size(), sched::atNanos(t_ms * kMs + kMs));
  };
  EXPECT_TRUE(feed(10, 100));
  EXPECT_TRUE(feed(11, 110));
  EXPECT_TRUE(feed(14, 140));   // 12 and 13 lost
  EXPECT_FALSE(feed(13, 130));  // overtaken: refused, not filed behind the newer one
  EXPECT_FALSE(feed(14, 150));  // duplicate sequence
  EXPECT_FALSE(feed(15, 140));  // newer sequence, same time: the timestamp did not advance
  auto st = tracker->stats();
  EXPECT_EQ(st.samples, 3);
  EXPECT_EQ(st.lost, 2);
  EXPECT_EQ(st.out_of_order, 3);
}

TEST(UdpTracker, FollowsTheSequenceAcrossItsWrapAndAcrossASenderRestart) {
  auto tracker = openTracker();
  const auto feed = [&](std::uint32_t seq, std::int64_t t_ms) {
    const auto b = mono(seq, t_ms * kMs, {1000, 500, 1650});
    return tracker->accept(b, b.size(), sched::atNanos(t_ms * kMs + kMs));
  };
  // Serial-number arithmetic: 0xFFFFFFFF is followed by 0 with nothing lost.
  EXPECT_TRUE(feed(0xFFFFFFFEu, 100));
  EXPECT_TRUE(feed(0xFFFFFFFFu, 110));
  EXPECT_TRUE(feed(0, 120));
  EXPECT_TRUE(feed(2, 130));
  EXPECT_EQ(tracker->stats().lost, 1);
  EXPECT_EQ(tracker->stats().out_of_order, 0);
  // A jump back by kTrackerRestartGap or more is a sender that started again: its history is
  // dropped and the new stream accepted, even with an earlier clock.
  EXPECT_TRUE(feed(2 - static_cast<std::uint32_t>(kTrackerRestartGap), 50));
  EXPECT_EQ(tracker->stats().restarts, 1);
  EXPECT_EQ(tracker->stats().lost, 1);
  auto e = tracker->eyeAt(sched::atNanos(60 * kMs));
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->predicted);  // one sample since the restart: held
  EXPECT_EQ(e->measured_at, sched::atNanos(50 * kMs));
  // One step less than the gap is reordering, refused.
  EXPECT_TRUE(feed(5000, 70));
  EXPECT_FALSE(feed(5000 - static_cast<std::uint32_t>(kTrackerRestartGap) + 1, 80));
  EXPECT_EQ(tracker->stats().out_of_order, 1);
}

TEST(UdpTracker, EstimatesTheSenderClockOffsetFromTheFastestDatagram) {
  auto tracker = openTracker();
  // Sender clock = unit clock - 7 s; network delays 1.0 to 3.0 ms, the fastest 1.0 ms.
  const std::int64_t offset = 7'000 * kMs;
  const cv::Vec3d v(1000, 0, 0);  // mm/s
  for (int k = 0; k < 20; ++k) {
    const std::int64_t truth = 10'000 * kMs + k * 10 * kMs;
    TrackerDatagram d;
    d.sequence = static_cast<std::uint32_t>(k);
    d.timestamp_ns = truth - offset;
    d.sender_clock = true;
    d.a = cv::Vec3d(0, 500, 1650) + v * (static_cast<double>(k) * 0.010);
    const auto b = encodeTrackerDatagram(d);
    const std::int64_t delay = kMs + (k * 7 % 5) * kMs / 2;
    ASSERT_TRUE(tracker->accept(b, b.size(), sched::atNanos(truth + delay)));
  }
  ASSERT_TRUE(tracker->senderClockOffset());
  EXPECT_EQ(tracker->senderClockOffset()->count(), offset + kMs);
  const std::int64_t newest = 10'000 * kMs + 190 * kMs;
  auto e = tracker->eyeAt(sched::atNanos(newest + 30 * kMs));
  ASSERT_TRUE(e);
  // Late by the fastest delay (docs/tracker.md): measured 1 ms after the truth, so the eye is
  // predicted 1 ms short, 1 mm at 1 m/s.
  EXPECT_EQ(e->measured_at, sched::atNanos(newest + kMs));
  EXPECT_NEAR(e->eye_mm[0][0], 1000.0 * (0.190 + 0.030 - 0.001), 1e-6);
}

// Latency compensation on a curve: a head going round a 500 mm circle every 2 s (1.57 m/s,
// brisker than the office walker) sampled at 120 Hz, displayed 40 ms after each sample. The bound
// is the one docs/tracker.md derives for a least-squares line through uniformly spaced samples
// of a circle: with L = lead + (newest - mean sample time) and x = omega L,
// |error| <= R (cosh x - 1 + 2 (sinh x - x)).
TEST(UdpTracker, PredictionOnACircleMeetsTheDerivedBoundAndBeatsHolding) {
  auto tracker = openTracker();
  test::LoopbackSender tx(tracker->port());
  const double R = 500.0, omega = std::numbers::pi;  // rad/s
  const cv::Vec3d c(1500, 1500, 1650);
  const auto truth = [&](std::int64_t t_ns) {
    const double a = omega * static_cast<double>(t_ns) * 1e-9;
    return c + cv::Vec3d(R * std::cos(a), R * std::sin(a), 0);
  };
  const std::int64_t step = 8'333'333, lead = 40 * kMs;
  double worst = 0, worst_hold = 0, sum = 0, sum_hold = 0;
  int n = 0;
  for (int k = 0; k < 360; ++k) {  // 3 s: one and a half turns
    const std::int64_t t = 1000 * kMs + k * step;
    ASSERT_TRUE(tx.send(mono(static_cast<std::uint32_t>(k), t, truth(t))));
    ASSERT_EQ(*tracker->poll(sched::atNanos(t + kMs)), 1);
    if (k < 7) continue;  // until the 50 ms window is full
    auto e = tracker->eyeAt(sched::atNanos(t + lead));
    ASSERT_TRUE(e);
    ASSERT_TRUE(e->predicted);
    const double err = cv::norm(e->eye_mm[0] - truth(t + lead));
    const double hold = cv::norm(truth(t) - truth(t + lead));
    worst = std::max(worst, err);
    worst_hold = std::max(worst_hold, hold);
    sum += err;
    sum_hold += hold;
    ++n;
  }
  // The fit takes the 7 samples within 50 ms (0 to 6 steps back), mean 3 steps back.
  const double L = static_cast<double>(lead + 3 * step) * 1e-9;
  const double x = omega * L;
  const double bound = R * (std::cosh(x) - 1 + 2 * (std::sinh(x) - x));
  const double chord = 2 * R * std::sin(omega * static_cast<double>(lead) * 1e-9 / 2);
  RecordProperty("worst_error_mm", std::to_string(worst));
  RecordProperty("bound_mm", std::to_string(bound));
  std::printf(
      "circle R %.0f mm, 1.57 m/s, lead 40 ms: predicted worst %.3f mm mean %.3f mm "
      "(bound %.3f mm); held worst %.3f mm mean %.3f mm\n",
      R, worst, sum / n, bound, worst_hold, sum_hold / n);
  // docs/tracker.md publishes the bound (11.88 mm), the predicted error (9.72 mm, worst and mean:
  // on a circle it is the same every frame) and holding's error (62.79 mm). The bound and the
  // chord are formulas: held at the page's figures to their printed resolution. The predicted
  // error is held under the derived bound, 1.22 times the published figure (the rule's 1.5x would
  // be 14.58 mm, looser than the bound), and so is the mean, which cannot exceed the worst.
  EXPECT_NEAR(bound, 11.88, 0.005);
  EXPECT_NEAR(chord, 62.79, 0.005);
  EXPECT_LE(worst, bound);
  EXPECT_NEAR(worst_hold, chord, 1e-6);  // holding is off by the chord, every frame
  EXPECT_LT(worst, worst_hold / 4);
  EXPECT_LT(sum / n, sum_hold / n / 4);
  EXPECT_EQ(tracker->stats().samples, 360);
}

TEST(UdpTracker, MarksAnswersStaleWhenSamplesStopAndCountsTheIntervals) {
  auto tracker = openTracker();
  const auto feed = [&](std::uint32_t seq, std::int64_t t_ms, double x) {
    const auto b = mono(seq, t_ms * kMs, {x, 500, 1650});
    tracker->accept(b, b.size(), sched::atNanos(t_ms * kMs));
  };
  feed(0, 0, 1000);
  feed(1, 10, 1010);
  auto fresh = tracker->eyeAt(sched::atNanos(110 * kMs));  // exactly max_lead
  ASSERT_TRUE(fresh);
  EXPECT_FALSE(fresh->stale);
  EXPECT_NEAR(fresh->eye_mm[0][0], 1110.0, 1e-9);
  for (std::int64_t t_ms : {111, 200, 5000}) {
    auto e = tracker->eyeAt(sched::atNanos(t_ms * kMs));
    ASSERT_TRUE(e);
    EXPECT_TRUE(e->stale);
    EXPECT_EQ(e->eye_mm[0], cv::Vec3d(1010, 500, 1650));  // held
    EXPECT_EQ(e->measured_at, sched::atNanos(10 * kMs));
  }
  EXPECT_EQ(tracker->stats().stale_intervals, 1);
  EXPECT_EQ(tracker->stats().stale_answers, 3);
  feed(2, 5000, 1020);
  feed(3, 5010, 1030);
  EXPECT_FALSE(tracker->eyeAt(sched::atNanos(5020 * kMs))->stale);
  EXPECT_TRUE(tracker->eyeAt(sched::atNanos(6000 * kMs))->stale);
  EXPECT_EQ(tracker->stats().stale_intervals, 2);
}

TEST(UdpTracker, RefusesABadAddressOrPort) {
  UdpTrackerConfig c;
  c.address = "localhost";
  auto a = UdpTracker::open(c);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().find("address 'localhost': expected an IPv4 address"), std::string::npos);
  c.address = "127.0.0.1";
  c.port = 70000;
  auto p = UdpTracker::open(c);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().find("port 70000: expected 0 to 65535"), std::string::npos);
  // The same port twice: the second bind fails with the system's reason.
  auto first = openTracker();
  c.port = first->port();
  auto second = UdpTracker::open(c);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().find("bind:"), std::string::npos);
}

}  // namespace
}  // namespace procam::unit
