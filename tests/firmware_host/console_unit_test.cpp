// The console's parts on their own: the executive feed's figures against hand-made statistics,
// runs added up, PNG and false colour, the JSON of a plan and the
// terminal status text, the address parser and the loopback rule.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "firmware_host/console/console_client.hpp"
#include "firmware_host/console/console_json.hpp"
#include "firmware_host/console/console_server.hpp"
#include "firmware_host/console/executive_feed.hpp"
#include "firmware_host/console/images.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"

namespace procam::console {
namespace {

TEST(ConsoleFeed, LatencyViewKeepsEveryBucketAndTheFigures) {
  sched::LatencyHistogram h;
  for (int us = 1; us <= 100; ++us) h.add(sched::Nanos(us * 1000 + 300));
  h.add(sched::Nanos(100'300));  // a second sample in the 100 us bucket
  const LatencyView v = latencyView(h);
  ASSERT_EQ(v.buckets.size(), 100u);
  EXPECT_EQ(v.buckets.front().us, 1);
  EXPECT_EQ(v.buckets.back().us, 100);
  EXPECT_EQ(v.buckets.back().count, 2u);
  EXPECT_EQ(v.count, 101u);
  EXPECT_DOUBLE_EQ(v.max_us, 100.3);
  EXPECT_DOUBLE_EQ(v.min_us, 1.3);
  EXPECT_DOUBLE_EQ(v.p99_us, h.percentileUs(0.99));
  EXPECT_GE(v.p99_us, 99);
}

TEST(ConsoleFeed, TasksAndCountersFromStats) {
  sched::ExecutiveStats s;
  s.frames = 120;
  s.frames_skipped = 3;
  s.invalidated = 7;
  s.tasks = {{"decode",
              4,
              1,
              2,
              0,
              sched::Nanos(100),
              sched::Nanos(4000),
              sched::Nanos(8000),
              sched::Nanos(2500),
              {}},
             {"render",
              0,
              3,
              0,
              1,
              sched::Nanos(0),
              sched::Nanos(0),
              sched::Nanos(0),
              sched::Nanos(4000),
              {}}};
  const auto t = taskViews(s.tasks);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[0].mean_us, 2.0);  // 8000 ns over 4 runs
  EXPECT_DOUBLE_EQ(t[0].max_us, 4.0);
  EXPECT_DOUBLE_EQ(t[0].budget_us, 2.5);
  EXPECT_DOUBLE_EQ(t[1].mean_us, 0.0);  // never ran: no division by zero
  const CounterSample c = counterSample(s, 2.0, 5);
  EXPECT_EQ(c.overruns, 4u);
  EXPECT_EQ(c.slips, 2u);
  EXPECT_EQ(c.invalidated, 7u);
  EXPECT_EQ(c.dropped_frames, 3u);
  EXPECT_EQ(c.usb_errors, 5u);
}

TEST(ConsoleFeed, HistoryIsBoundedAndKeepsTheLatest) {
  ExecutiveConsoleFeed feed({.history = 3});
  EXPECT_FALSE(feed.hasData());
  for (int i = 1; i <= 5; ++i) {
    sched::ExecutiveStats s;
    s.frames = i * 30;
    feed.update(s, sched::atNanos(i * 500'000'000LL));
  }
  const auto h = feed.counters();
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h.front().frame, 90);
  EXPECT_EQ(h.back().frame, 150);
  EXPECT_DOUBLE_EQ(h.back().t_s, 2.5);
  EXPECT_EQ(feed.frames(), 150);
  EXPECT_DOUBLE_EQ(feed.uptimeS(), 2.5);
}

// Two runs of the executive as the console shows them: one unit, one set of counters.
TEST(ConsoleFeed, RunsAddUpToOneUnit) {
  sched::ExecutiveStats a, b;
  a.frames = 600;
  a.frames_skipped = 2;
  a.invalidated = 7;
  a.wake.add(sched::Nanos(3'400));
  a.wake.add(sched::Nanos(90'000));
  a.tasks = {{"capture",
              20,
              1,
              2,
              0,
              sched::Nanos(10),
              sched::Nanos(900),
              sched::Nanos(4000),
              sched::Nanos(500),
              {}}};
  b.frames = 30;
  b.invalidated = 1;
  b.wake.add(sched::Nanos(5'900));
  b.tasks = {{"capture",
              1,
              0,
              0,
              3,
              sched::Nanos(50),
              sched::Nanos(400),
              sched::Nanos(400),
              sched::Nanos(500),
              {}}};
  b.lock_state = sched::LockState::Locked;
  const sched::ExecutiveStats s = combineRuns(a, b);
  EXPECT_EQ(s.frames, 630);
  EXPECT_EQ(s.frames_skipped, 2);
  EXPECT_EQ(s.invalidated, 8u);
  EXPECT_EQ(s.wake.count(), 3u);
  EXPECT_EQ(s.wake.bucket(3), 1u);
  EXPECT_EQ(s.wake.bucket(5), 1u);
  EXPECT_EQ(s.wake.bucket(90), 1u);
  ASSERT_EQ(s.tasks.size(), 1u);
  EXPECT_EQ(s.tasks[0].runs, 21u);
  EXPECT_EQ(s.tasks[0].overruns, 1u);
  EXPECT_EQ(s.tasks[0].slips, 2u);
  EXPECT_EQ(s.tasks[0].deferred, 3u);
  EXPECT_EQ(s.tasks[0].min, sched::Nanos(10));
  EXPECT_EQ(s.tasks[0].max, sched::Nanos(900));
  EXPECT_EQ(s.tasks[0].total, sched::Nanos(4400));
  EXPECT_EQ(s.lock_state, sched::LockState::Locked);
  const LatencyView v = latencyView(s.wake);
  ASSERT_EQ(v.buckets.size(), 3u);
  EXPECT_EQ(v.buckets[2].us, 90);
}

TEST(ConsoleImages, PngRoundTripsAndFalseColourBlacksOutInvalid) {
  cv::Mat g(10, 20, CV_8UC1);
  cv::randu(g, 0, 255);
  auto png = encodePng(g);
  ASSERT_TRUE(png);
  const std::vector<unsigned char> bytes(png->begin(), png->end());
  const cv::Mat back = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(back != g), 0);
  EXPECT_FALSE(encodePng(cv::Mat()));
  EXPECT_FALSE(encodePng(cv::Mat(4, 4, CV_64FC1)));

  cv::Mat m(2, 3, CV_32FC1);
  m.at<float>(0, 0) = 0;
  m.at<float>(0, 1) = 50;
  m.at<float>(0, 2) = 100;
  m.row(1).setTo(std::numeric_limits<float>::quiet_NaN());
  const cv::Mat c = falseColour(m);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(1, 1), cv::Vec3b(0, 0, 0));
  EXPECT_NE(c.at<cv::Vec3b>(0, 0), c.at<cv::Vec3b>(0, 2));
}

TEST(ConsoleJson, PlanCarriesSlotTimesAndTriggers) {
  sched::SlotPlan plan;
  plan.projectors = 1;
  plan.cameras = 1;
  sched::FramePlan f;
  f.projectors.assign(1, std::vector<sched::Slot>(24));
  f.projectors[0][3] = {sched::SlotRole::Pattern, sched::kLedGreen, 2};
  f.triggers.push_back({3, 0, 0, sched::Nanos(60'000), sched::Nanos(500'000)});
  plan.frames.push_back(f);
  const auto j = planJson(plan, 60);
  EXPECT_EQ(j["frames"][0]["projectors"][0][3]["role"], "pattern");
  EXPECT_EQ(j["frames"][0]["projectors"][0][3]["index"], 2);
  EXPECT_EQ(j["frames"][0]["projectors"][0][0]["role"], "dark");
  EXPECT_DOUBLE_EQ(j["frames"][0]["triggers"][0]["offset_us"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(j["frames"][0]["triggers"][0]["exposure_us"].get<double>(), 500.0);
  // I1: slot k starts at floor(k * P / 24) ns, P = 16,666,667 ns.
  EXPECT_DOUBLE_EQ(j["slot_start_us"][3].get<double>(), 2083.333);
  EXPECT_DOUBLE_EQ(j["frame_period_us"].get<double>(), 16666.667);
}

TEST(ConsoleClient, StatusTextShowsWhatATechnicianChecks) {
  ConsoleStatus s;
  s.unit = "u1";
  s.mode = "hidden";
  s.uptime_s = 12.5;
  s.frames = 750;
  s.lock_state = "locked";
  s.lock_phase_error_us = 3.25;
  s.errors = {"task decode overran its budget 2 time(s)"};
  const std::string text = formatStatusText(
      statusJson(s), tasksJson({{"decode", 10, 2, 0, 0, 2500, 1200, 3100, 1150, 3050}}),
      latencyJson({{}, 10, 0, 1, 2, 9, 11}), countersJson({{750, 12.5, 2, 0, 4, 1, 0}}));
  EXPECT_NE(text.find("unit u1: mode hidden, up 12.5 s, 750 frames"), std::string::npos) << text;
  EXPECT_NE(text.find("frame lock: locked, phase error 3.2 us"), std::string::npos) << text;
  EXPECT_NE(text.find("p99 9 max 11.0 us (n=10)"), std::string::npos) << text;
  EXPECT_NE(text.find("overruns 2, slips 0, invalidated 4, dropped frames 1"), std::string::npos)
      << text;
  EXPECT_NE(text.find("OVER BUDGET"), std::string::npos) << text;
  EXPECT_NE(text.find("decode          10         2      0   1200.0   1150.0   3050.0  3100.0"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("error: task decode overran its budget 2 time(s)"), std::string::npos)
      << text;
}

TEST(ConsoleServerRules, LoopbackHosts) {
  EXPECT_TRUE(isLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(isLoopbackHost("127.1.2.3"));
  EXPECT_TRUE(isLoopbackHost("::1"));
  EXPECT_TRUE(isLoopbackHost("localhost"));
  EXPECT_FALSE(isLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(isLoopbackHost("192.168.1.5"));
}

}  // namespace
}  // namespace procam::console
