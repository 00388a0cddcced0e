// `procam track-send` end to end: the built program sends to a UdpTracker over loopback; what it
// sent is checked on the receiving side (count, sequence, stereo geometry, the circle's radius).
// The program paces itself on the monotonic clock; nothing here depends on how long that takes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "firmware_host/tracker/tracker_udp.hpp"
#include "sched/monotonic_clock.hpp"
#include "tests/support/run_command.hpp"

namespace procam::unit {
namespace {

const std::string kProcam = PROCAM_BINARY;

std::unique_ptr<UdpTracker> openTracker() {
  UdpTrackerConfig c;
  c.port = 0;
  auto t = UdpTracker::open(c);
  if (!t) throw std::runtime_error(t.error());
  return std::move(*t);
}

TEST(TrackSend, SendsAStereoCircleTheTrackerReceives) {
  auto tracker = openTracker();
  const std::string to = "127.0.0.1:" + std::to_string(tracker->port());
  auto r = test::runCommand(kProcam + " track-send --to " + to +
                            " --circle 1500,1500,1650,400 --rate 1000 --count 25 --ipd 63");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("sent 25 datagrams to " + to + " (sequence 0 to 24)"), std::string::npos)
      << r.out;
  sched::MonotonicClock clock;  // the sender stamped this host's monotonic clock
  const sched::TimePoint now = clock.now();
  auto n = tracker->poll(now);
  ASSERT_TRUE(n) << n.error();
  EXPECT_EQ(*n, 25) << tracker->stats().last_refusal;
  const auto st = tracker->stats();
  EXPECT_EQ(st.lost, 0);
  EXPECT_EQ(st.malformed, 0);
  // At the newest sample's own time the fitted line of each eye lies within a/2 (u^2 - s^2) of
  // the circle (docs/tracker.md; a = v^2/R = 0.99 m/s^2, 8 samples 1 ms apart: u = 3.5 ms,
  // s^2 = 5.25 ms^2, so 3.5 um), so the IPD and the radius come back to 0.01 mm.
  auto e = tracker->eyeAt(now);
  ASSERT_TRUE(e);
  auto at_sample = tracker->eyeAt(e->measured_at);
  ASSERT_TRUE(at_sample);
  ASSERT_EQ(at_sample->count, 2);
  EXPECT_NEAR(cv::norm(at_sample->eye_mm[1] - at_sample->eye_mm[0]), 63.0, 0.01);
  const cv::Vec3d head = at_sample->centre();
  EXPECT_NEAR(std::hypot(head[0] - 1500, head[1] - 1500), 400.0, 0.01);
  EXPECT_NEAR(head[2], 1650.0, 1e-6);
}

TEST(TrackSend, PlaysAPathFileToItsEnd) {
  auto tracker = openTracker();
  const auto file = std::filesystem::temp_directory_path() /
                    ("procam_track_path_" + std::to_string(tracker->port()) + ".txt");
  {
    std::ofstream out(file);
    out << "# t_s x y z (mm)\n0 800 500 1650\n0.055 855 500 1650\n";
  }
  auto r =
      test::runCommand(kProcam + " track-send --to 127.0.0.1:" + std::to_string(tracker->port()) +
                       " --path " + file.string() + " --rate 100 --start-sequence 4294967294");
  std::filesystem::remove(file);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  sched::MonotonicClock clock;
  EXPECT_EQ(*tracker->poll(clock.now()), 6);  // t = 0, 10, ..., 50 ms
  EXPECT_EQ(tracker->stats().lost, 0);        // across the sequence wrap
  auto e = tracker->eyeAt(clock.now());
  ASSERT_TRUE(e);
  auto last = tracker->eyeAt(e->measured_at);
  EXPECT_NEAR(last->eye_mm[0][0], 850.0, 1e-6);  // 1 mm/ms, the sample at 50 ms
}

TEST(TrackSend, BadInputGetsOneMessageAndExitCodeTwo) {
  auto no_port = test::runCommand(kProcam + " track-send --to 127.0.0.1 --circle 0,0,0,1");
  EXPECT_EQ(no_port.exit_code, 2);
  EXPECT_NE(no_port.out.find("--to '127.0.0.1': expected HOST:PORT"), std::string::npos)
      << no_port.out;
  auto both = test::runCommand(kProcam + " track-send --to 127.0.0.1:9");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.out.find("expected exactly one of --path FILE and --circle"), std::string::npos);
  auto missing =
      test::runCommand(kProcam + " track-send --to 127.0.0.1:9 --path /nonexistent/p.txt");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("/nonexistent/p.txt: cannot read (No such file or directory)"),
            std::string::npos);
  auto ipd = test::runCommand(kProcam + " track-send --to 127.0.0.1:9 --circle 0,0,0,1 --ipd 6.3");
  EXPECT_EQ(ipd.exit_code, 2);
  EXPECT_NE(ipd.out.find("--ipd '6.3'"), std::string::npos);
  auto help = test::runCommand(kProcam + " track-send --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("usage: procam track-send"), std::string::npos);
}

}  // namespace
}  // namespace procam::unit
