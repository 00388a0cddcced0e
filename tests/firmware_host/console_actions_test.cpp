// The console's scan and calibrate actions and its USB error count, over loopback against the
// job's simulated unit (unit::SimUnit): a hidden scan whose decoded columns, depth, coverage and
// blend masks become pictures, a calibration started and reported through the unit, and the
// failed status polls of an unplugged DLPC350 behind the real driver.
#include <cstdio>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/firmware_host/console_test_support.hpp"

namespace procam::console {
namespace {

using nlohmann::json;

// The hidden scan: the plan's pattern slots decoded per camera-projector pair, the model built,
// and its products as pictures.
TEST_F(ConsoleApi, ScanDecodesHiddenPatternsIntoEveryPictureKind) {
  ASSERT_EQ(get("/api/image/coverage/0", 404)["error"], "no coverage image for projector 0 yet");
  auto r = post({{"action", "scan"}, {"who", "cy"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(get("/api/status")["mode"], "scanning");
  EXPECT_EQ(post({{"action", "scan"}, {"who", "cy"}})->status, 409) << "one scan at a time";
  ASSERT_TRUE(eventually([] { return console_->scansDone() == 1; }, 400))
      << get("/api/status").dump();
  const json s = get("/api/status");
  EXPECT_NE(s["mode"], "scanning");
  EXPECT_TRUE(s["progress"].get<std::string>().starts_with("scan done: 10 pairs")) << s.dump();
  auto varied = [](const cv::Mat& img) {
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd);
    return sd[0] > 1.0;
  };
  for (int c = 0; c < 2; ++c) {
    const cv::Mat cols = picture("/api/image/columns/" + std::to_string(c));
    ASSERT_EQ(cols.size(), cv::Size(640, 480));
    EXPECT_EQ(cols.type(), CV_8UC3) << "false colour";
    EXPECT_TRUE(varied(cols)) << "camera " << c << "'s decoded columns are not uniform";
    const cv::Mat depth = picture("/api/image/depth/" + std::to_string(c));
    ASSERT_EQ(depth.size(), cv::Size(640, 480));
    EXPECT_TRUE(varied(depth)) << "camera " << c << "'s depth is not uniform";
  }
  // Coverage comes from the decoder's maps, the blend masks from the renderer on the model: two
  // products of one scan. The 1998 office's cameras see most of the walls: at least three
  // projectors land largely where a camera sees, and there the renderer lights at least half of
  // what was decoded (the model drops points the fusion rejects).
  int covered_total = 0, well_covered = 0;
  for (int p = 0; p < 5; ++p) {
    const cv::Mat cover = picture("/api/image/coverage/" + std::to_string(p));
    ASSERT_EQ(cover.size(), cv::Size(800, 600));
    const cv::Mat blend = picture("/api/image/blend/" + std::to_string(p));
    ASSERT_EQ(blend.size(), cv::Size(800, 600));
    const int lit = cv::countNonZero(cover), both = cv::countNonZero(cover & (blend > 0));
    std::printf("projector %d: coverage %d px, blend lit %d px, both %d\n", p, lit,
                cv::countNonZero(blend), both);
    EXPECT_GT(lit, 0) << "projector " << p << " lights something a camera sees";
    covered_total += lit;
    if (lit < 800 * 600 / 20) continue;
    ++well_covered;
    EXPECT_TRUE(varied(blend)) << "projector " << p << "'s blend mask ramps at its edges";
    EXPECT_GT(both, lit / 2) << "projector " << p << ": decoded pixels the renderer lights";
  }
  EXPECT_GE(well_covered, 3);
  EXPECT_LT(covered_total, 5 * 800 * 600) << "not every projector pixel lands where a camera sees";
  const json log = get("/api/actions");
  bool logged = false;
  for (const auto& e : log["actions"])
    logged = logged || (e["action"] == "scan" && e["who"] == "cy" && e["result"] == "ok");
  EXPECT_TRUE(logged);
}

// Last: the calibration runs through the unit (minutes on the shared VM), so this checks that it
// starts, reports its progress and holds other actions off; the fixture's teardown stops it.
TEST_F(ConsoleApi, CalibrateStartsThroughTheUnitAndReportsProgress) {
  auto r = post({{"action", "calibrate"}, {"who", "di"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(get("/api/status")["mode"], "calibrating");
  // Progress lines from the calibration itself (unit::calibrateUnit), past the pose planning.
  // (Polled from the backend: the HTTP rate limit is for browsers, not for this loop.)
  EXPECT_TRUE(eventually(
      [] {
        const std::string p = console_->status().progress;
        return p.starts_with("calibrating: ") && p.find("planning") == std::string::npos &&
               p.find("waiting") == std::string::npos;
      },
      120))
      << console_->status().progress;
  auto scan = post({{"action", "scan"}, {"who", "di"}});
  EXPECT_EQ(scan->status, 409);
  EXPECT_EQ(json::parse(scan->body)["error"],
            "scan: the unit is calibrating: wait for it to finish");
  EXPECT_EQ(get("/api/actions")["actions"].back()["who"], "di");
}

// A console of its own on a unit whose first projector's USB controller is unplugged for a
// while: the real DLPC350 driver's failed status polls reach the counters and the status.
TEST(ConsoleUsb, UnpluggedControllerRaisesTheUsbErrorCount) {
  unit::SimUnitOptions uopt;
  uopt.captures = false;  // timing and counters only: fast
  uopt.dlpc350_for_all = true;
  uopt.faults.usb_unplug = {0, 120, 240};
  TestUnit t = makeUnit(uopt);
  ASSERT_TRUE(t.sim);
  ASSERT_TRUE(t.sim->hasController(0));
  auto u = SimUnitConsole::create(*t.sim, {});
  ASSERT_TRUE(u) << u.error();
  (*u)->start();
  ServerOptions o;
  o.port = 0;
  auto s = ConsoleServer::start(**u, o);
  ASSERT_TRUE(s) << s.error();
  ASSERT_TRUE(eventually([&] { return (*u)->feed().frames() > 330; }));
  httplib::Client c("127.0.0.1", (*s)->port());
  const json counters = json::parse(c.Get("/api/counters")->body);
  std::uint64_t before = 0, during = 0, after = 0;
  std::int64_t last_frame = 0;
  for (const auto& e : counters["samples"]) {
    const std::int64_t f = e["frame"];
    const std::uint64_t n = e["usb_errors"];
    if (f <= 120) before = std::max(before, n);
    if (f > 150 && f <= 240) during = n;
    if (f > 300) after = n;
    last_frame = f;
  }
  EXPECT_GT(last_frame, 300);
  EXPECT_EQ(before, 0u) << "no USB error while plugged in";
  EXPECT_GT(during, 0u) << "failed status polls while unplugged";
  EXPECT_GE(after, during) << "the count is cumulative";
  const json status = json::parse(c.Get("/api/status")->body);
  bool named = false;
  for (const auto& e : status["errors"])
    named = named || e.get<std::string>().find("USB error(s)") != std::string::npos;
  EXPECT_TRUE(named) << status.dump();
  (*s)->stop();
  (*u)->stop();
}

}  // namespace
}  // namespace procam::console
