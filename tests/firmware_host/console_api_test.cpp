// The console's JSON API over loopback against the job's simulated unit (unit::SimUnit: the
// default unit's plan on a real executive, the real drivers on simulated devices, the simulated
// office's light): every endpoint, the refusals (malformed JSON, unknown pattern, oversize body,
// no token), a test pattern that reaches the simulated projector's next frame, pause and resume.
// The scan, calibrate and USB tests: console_actions_test.cpp.
#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "firmware_host/display/display_test_patterns.hpp"
#include "tests/firmware_host/console_static_backend.hpp"
#include "tests/firmware_host/console_test_support.hpp"
#include "tests/support/run_command.hpp"

namespace procam::console {
namespace {

using nlohmann::json;

TEST_F(ConsoleApi, IndexListsEveryEndpoint) {
  const json doc = get("/api");
  std::vector<std::string> paths;
  for (const auto& e : doc["endpoints"]) paths.push_back(e["path"]);
  for (const char* p :
       {"/api/status", "/api/plan", "/api/latency", "/api/tasks", "/api/counters", "/api/residuals",
        "/api/patterns", "/api/image/{kind}/{index}", "/api/actions", "/api/action"})
    EXPECT_NE(std::find(paths.begin(), paths.end(), p), paths.end()) << p;
}

TEST_F(ConsoleApi, StatusNamesTheUnitsDevicesAndCountsFrames) {
  const json s = get("/api/status");
  EXPECT_EQ(s["unit"], "default");
  ASSERT_EQ(s["projectors"].size(), console_->unit().projectors.size());
  for (std::size_t i = 0; i < s["projectors"].size(); ++i)
    EXPECT_EQ(s["projectors"][i], console_->unit().projectors[i].name);
  ASSERT_EQ(s["cameras"].size(), 2u);
  EXPECT_EQ(s["cameras"][0], "cam_left");
  EXPECT_GT(s["frames"].get<std::int64_t>(), 60);
  // Uptime on the unit's clock is the frames' time: frames at 60 Hz.
  EXPECT_NEAR(s["uptime_s"].get<double>(), s["frames"].get<double>() / 60.0, 30 / 60.0 + 1e-3);
  EXPECT_TRUE(s["frame_lock"]["state"].is_string());
  EXPECT_TRUE(s["errors"].is_array());
  EXPECT_EQ(s["backends"].size(), 5u + 2u + 1u);
  // A later read sees the simulation move on.
  const auto first = s["frames"].get<std::int64_t>();
  // At most ~30 reads a second: the server refuses more than 50 (a slow build waits long here).
  EXPECT_TRUE(eventually([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return get("/api/status")["frames"].get<std::int64_t>() > first;
  }));
}

TEST_F(ConsoleApi, PlanIsTheUnitsCycleSlotForSlot) {
  const json p = get("/api/plan");
  const sched::SlotPlan plan = console_->plan();
  EXPECT_EQ(p["kind"], "hidden");
  ASSERT_EQ(p["slots_per_frame"], 24);
  ASSERT_EQ(p["frames"].size(), plan.frames.size());
  ASSERT_EQ(p["slot_start_us"].size(), 25u);
  EXPECT_NEAR(p["slot_start_us"][24].get<double>(), 1e6 / 60.0, 0.001);
  EXPECT_NEAR(p["slot_start_us"][1].get<double>(), 694.444, 0.001);  // floor(P/24) ns
  std::size_t triggers = 0;
  for (std::size_t f = 0; f < plan.frames.size(); ++f) {
    const auto& jf = p["frames"][f];
    ASSERT_EQ(jf["projectors"].size(), 5u);
    for (std::size_t j = 0; j < 5; ++j)
      for (std::size_t k = 0; k < 24; ++k)
        ASSERT_EQ(jf["projectors"][j][k]["role"],
                  sched::roleName(plan.frames[f].projectors[j][k].role));
    ASSERT_EQ(jf["triggers"].size(), plan.frames[f].triggers.size());
    for (std::size_t t = 0; t < plan.frames[f].triggers.size(); ++t) {
      const auto& want = plan.frames[f].triggers[t];
      EXPECT_EQ(jf["triggers"][t]["slot"], want.slot);
      EXPECT_EQ(jf["triggers"][t]["camera"], want.camera);
      EXPECT_EQ(jf["triggers"][t]["projector"], want.projector);
      EXPECT_DOUBLE_EQ(jf["triggers"][t]["exposure_us"].get<double>(),
                       sched::toMicros(want.exposure));
      ++triggers;
    }
  }
  EXPECT_GT(triggers, 0u);
}

TEST_F(ConsoleApi, LatencyHistogramAddsUpToItsCount) {
  const json l = get("/api/latency");
  std::uint64_t sum = l["overflow"];
  for (const auto& b : l["buckets"]) sum += b[1].get<std::uint64_t>();
  EXPECT_EQ(sum, l["count"].get<std::uint64_t>());
  EXPECT_GT(l["count"].get<std::uint64_t>(), 60u);  // at least one wake a frame
  EXPECT_LE(l["p99_us"].get<double>(), l["max_us"].get<double>() + 1);
  EXPECT_LE(l["min_us"].get<double>(), l["avg_us"].get<double>());
}

TEST_F(ConsoleApi, TasksAreTheUnitsTableWithItsBudgets) {
  const json t = get("/api/tasks");
  const auto& table = console_->unit().timing.tasks;
  ASSERT_EQ(t["tasks"].size(), table.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(t["tasks"][i]["name"], table[i].name);
    EXPECT_DOUBLE_EQ(t["tasks"][i]["budget_us"].get<double>(), sched::toMicros(table[i].budget));
    EXPECT_GE(t["tasks"][i]["max_us"].get<double>(), t["tasks"][i]["mean_us"].get<double>());
  }
}

TEST_F(ConsoleApi, CountersGrowInFrameOrder) {
  ASSERT_TRUE(eventually([] { return console_->counters().size() >= 3; }));
  const json c = get("/api/counters");
  const auto& s = c["samples"];
  ASSERT_GE(s.size(), 3u);
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_GT(s[i]["frame"].get<std::int64_t>(), s[i - 1]["frame"].get<std::int64_t>());
    EXPECT_GT(s[i]["t_s"].get<double>(), s[i - 1]["t_s"].get<double>());
    EXPECT_GE(s[i]["overruns"].get<std::uint64_t>(), s[i - 1]["overruns"].get<std::uint64_t>());
  }
  // The diagnostics task runs every 30 frames: that is the sampling step.
  EXPECT_EQ(s[1]["frame"].get<std::int64_t>() - s[0]["frame"].get<std::int64_t>(), 30);
}

TEST_F(ConsoleApi, ResidualsArePublishedViews) {
  console_->pictures().setResiduals(
      {{"cam_left pose 0", 0.31, 0.9, 54}, {"wall_north pose 0", 0.5, 1.4, 54}});
  const json r = get("/api/residuals");
  ASSERT_EQ(r["views"].size(), 2u);
  EXPECT_EQ(r["views"][1]["view"], "wall_north pose 0");
  EXPECT_DOUBLE_EQ(r["views"][0]["rms_px"].get<double>(), 0.31);
  EXPECT_EQ(r["views"][0]["points"], 54);
}

TEST_F(ConsoleApi, CameraCaptureIsAPngOfTheCamerasSize) {
  auto c = client();
  auto r = c.Get("/api/image/capture/0");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  const std::vector<unsigned char> bytes(r->body.begin(), r->body.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 1.0) << "the office has structure: a camera picture is not flat";
}

TEST_F(ConsoleApi, MapsAreFalseColourAndMissingOnesSayNoneYet) {
  const json none = get("/api/image/depth/1", 404);
  EXPECT_EQ(none["error"], "no depth image for camera 1 yet");
  cv::Mat cols(48, 64, CV_32FC1);
  for (int x = 0; x < 64; ++x) cols.col(x).setTo(static_cast<float>(x * 12.5));
  cols.at<float>(10, 10) = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(console_->pictures().publish(ImageKind::ColumnMap, 1, cols));
  auto c = client();
  auto r = c.Get("/api/image/columns/1");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const std::vector<unsigned char> bytes(r->body.begin(), r->body.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(img.size(), cols.size());
  EXPECT_EQ(img.at<cv::Vec3b>(10, 10), cv::Vec3b(0, 0, 0)) << "invalid pixels are black";
  EXPECT_NE(img.at<cv::Vec3b>(20, 0), img.at<cv::Vec3b>(20, 63)) << "low and high columns differ";
}

TEST_F(ConsoleApi, BadImageRequestsAreClear400s) {
  EXPECT_EQ(get("/api/image/xray/0", 400)["error"],
            "image kind 'xray': expected capture, columns, depth, coverage, blend or view");
  EXPECT_EQ(get("/api/image/capture/2", 400)["error"],
            "image capture index '2': expected a camera number 0 to 1");
  EXPECT_EQ(get("/api/image/blend/abc", 400)["error"],
            "image blend index 'abc': expected a projector number 0 to 4");
  // Found by fuzz_console_http: a kind or index that decodes to bytes that are not UTF-8 was
  // quoted into the message, whose JSON could not be written (500 "internal error").
  EXPECT_EQ(get("/api/image/%FF/0", 400)["error"],
            "image kind '\uFFFD': expected capture, columns, depth, coverage, blend or view");
  EXPECT_EQ(get("/api/image/capture/%C3", 400)["error"],
            "image capture index '\uFFFD': expected a camera number 0 to 1");
}

TEST_F(ConsoleApi, PageAndAssetsAreServedAndNothingElse) {
  auto c = client();
  auto r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("<title>procam console</title>"), std::string::npos);
  auto js = c.Get("/console.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  for (const char* path :
       {"/missing.js", "/../../etc/passwd", "/%2e%2e/CMakeLists.txt", "/api/nope"}) {
    auto m = c.Get(path);
    ASSERT_TRUE(m) << path;
    EXPECT_GE(m->status, 400) << path;
    EXPECT_LT(m->status, 500) << path;
    EXPECT_EQ(m->body.find("root:"), std::string::npos) << path;
  }
}

TEST_F(ConsoleApi, ActionsNeedTheToken) {
  const json body = {{"action", "pause"}, {"who", "mallory"}};
  auto none = post(body, "");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  auto wrong = post(body, "field-token-43");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_NE(json::parse(wrong->body)["error"].get<std::string>().find("token"), std::string::npos);
  EXPECT_NE(get("/api/status")["mode"], "paused");
}

TEST_F(ConsoleApi, MalformedAndUnknownRequestsAreClear400s) {
  auto c = client();
  const httplib::Headers h = {{"Authorization", std::string("Bearer ") + kToken}};
  auto bad = c.Post("/api/action", h, "{\"action\": \"pause\",", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(json::parse(bad->body)["error"].get<std::string>().find("expected a JSON object"),
            std::string::npos);
  auto unknown = post({{"action", "format_disk"}, {"who", "x"}});
  EXPECT_EQ(unknown->status, 400);
  EXPECT_EQ(json::parse(unknown->body)["error"],
            "action field 'action': value 'format_disk': expected test_pattern, scan, calibrate, "
            "pause or resume");
  auto pattern =
      post({{"action", "test_pattern"}, {"who", "x"}, {"projector", 0}, {"pattern", "zebra"}});
  EXPECT_EQ(pattern->status, 400);
  EXPECT_EQ(json::parse(pattern->body)["error"],
            "action field 'pattern': value 'zebra': expected one of white, black, crosshair, grid, "
            "checkerboard, grey_ramp, projector_number, none");
  auto projector =
      post({{"action", "test_pattern"}, {"who", "x"}, {"projector", 5}, {"pattern", "grid"}});
  EXPECT_EQ(projector->status, 400);
  EXPECT_EQ(json::parse(projector->body)["error"],
            "action field 'projector': value '5': expected a projector number 0 to 4");
  auto anonymous = post({{"action", "pause"}});
  EXPECT_EQ(anonymous->status, 400);
  EXPECT_NE(json::parse(anonymous->body)["error"].get<std::string>().find("'who'"),
            std::string::npos);
}

TEST_F(ConsoleApi, OversizeBodyIsRefusedWith413) {
  const std::string big = "{\"action\":\"pause\",\"who\":\"" + std::string(10'000, 'a') + "\"}";
  auto c = client();
  const httplib::Headers h = {{"Authorization", std::string("Bearer ") + kToken}};
  auto r = c.Post("/api/action", h, big, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(json::parse(r->body)["error"], "request body too large");
}

TEST_F(ConsoleApi, TestPatternShowsOnTheSimulatedProjectorFromTheNextFrame) {
  const std::int64_t asked_at = console_->feed().frames();
  auto r = post(
      {{"action", "test_pattern"}, {"who", "ana"}, {"projector", 1}, {"pattern", "crosshair"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  ASSERT_TRUE(eventually([] { return console_->patternShown(1).has_value(); }));
  const ShownPattern shown = *console_->patternShown(1);
  EXPECT_GE(shown.frame, asked_at);
  // What the office's light transport has projector 1 show then: the crosshair in every display
  // plane, the plan's code planes in the others (the hidden scanning goes on).
  ASSERT_EQ(shown.words.size(), cv::Size(800, 600));
  const sched::SlotPlan plan = console_->plan();  // by value: keep it while slots refers to it
  const auto& slots = plan.frame(shown.frame).projectors[1];
  const std::uint32_t display = displayMask(slots);
  ASSERT_NE(display, 0u);
  auto at = [&](const cv::Mat& w, int x, int y) {
    return static_cast<std::uint32_t>(w.at<std::int32_t>(y, x)) & display;
  };
  EXPECT_EQ(at(shown.words, 400, 300), display) << "centre of the cross: every display plane";
  EXPECT_EQ(at(shown.words, 0, 100), display) << "the border";
  EXPECT_EQ(at(shown.words, 100, 100), 0u) << "off the cross: dark";
  // The frame before was the unit's grey 0.5: some display planes lit off the cross too.
  ASSERT_FALSE(shown.before.empty());
  EXPECT_NE(at(shown.before, 100, 100), 0u);
  EXPECT_NE(at(shown.before, 100, 100), display);
  EXPECT_EQ(get("/api/status")["mode"], "test pattern on 1 projector(s)");

  const json log = get("/api/actions");
  const json& last = log["actions"].back();
  EXPECT_EQ(last["who"], "ana");
  EXPECT_EQ(last["action"], "test_pattern");
  EXPECT_EQ(last["args"]["pattern"], "crosshair");
  EXPECT_EQ(last["from"], "127.0.0.1");
  EXPECT_EQ(last["result"], "ok");

  ASSERT_EQ(
      post({{"action", "test_pattern"}, {"who", "ana"}, {"projector", 1}, {"pattern", "none"}})
          ->status,
      200);
  ASSERT_TRUE(eventually([] { return get("/api/status")["mode"] == "hidden"; }));
}

TEST_F(ConsoleApi, PauseHoldsEveryProjectorsFrameUntilResume) {
  ASSERT_EQ(post({{"action", "pause"}, {"who", "bo"}})->status, 200);
  EXPECT_EQ(get("/api/status")["mode"], "paused");
  const std::uint64_t held = console_->heldFrames();
  // Five projectors hold a frame each frame while paused (a few frames suffice: the machine is
  // shared and the simulated office slow).
  ASSERT_TRUE(eventually([&] { return console_->heldFrames() >= held + 5 * 4; }));
  auto refused =
      post({{"action", "test_pattern"}, {"who", "bo"}, {"projector", 0}, {"pattern", "white"}});
  EXPECT_EQ(refused->status, 409);
  EXPECT_EQ(json::parse(refused->body)["error"],
            "test_pattern: the display is paused: resume it first");
  auto scan = post({{"action", "scan"}, {"who", "bo"}});
  EXPECT_EQ(scan->status, 409);
  EXPECT_EQ(json::parse(scan->body)["error"], "scan: the display is paused: resume it first");
  ASSERT_EQ(post({{"action", "resume"}, {"who", "bo"}})->status, 200);
  EXPECT_NE(get("/api/status")["mode"], "paused");
  const std::uint64_t composed = console_->composedFrames();
  EXPECT_TRUE(eventually([&] { return console_->composedFrames() >= composed + 5 * 4; }));
  const json log = get("/api/actions");
  const auto& entries = log["actions"];
  ASSERT_GE(entries.size(), 4u);
  const json& last = entries.back();
  EXPECT_EQ(last["action"], "resume");
  EXPECT_EQ(last["who"], "bo");
  const json& refused_scan = entries[entries.size() - 2];
  EXPECT_EQ(refused_scan["action"], "scan");
  EXPECT_TRUE(refused_scan["result"].get<std::string>().starts_with("refused: "));
}

TEST_F(ConsoleApi, PatternsListsEveryTestPattern) {
  const json p = get("/api/patterns");
  EXPECT_EQ(p["patterns"].size(), unit::testPatternNames().size() + 1);
  EXPECT_EQ(p["patterns"][6], "projector_number");
  EXPECT_EQ(p["patterns"].back(), "none");
}

TEST_F(ConsoleApi, ProcamStatusPrintsTheUnitInATerminal) {
  const std::string at = "127.0.0.1:" + std::to_string(server_->port());
  auto r = test::runCommand(std::string(PROCAM_BIN) + " status --connect " + at);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("unit default: mode "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame lock: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("diagnostics"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("backend: camera cam_left"), std::string::npos) << r.out;
  auto bad = test::runCommand(std::string(PROCAM_BIN) + " status --connect nowhere");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--connect 'nowhere': expected HOST:PORT"), std::string::npos) << bad.out;
}

// Servers of their own for the limits and the binding rules (more: console_hardening_test).
TEST(ConsoleServerRules, RateLimitAnswers429) {
  StaticBackend b;
  ServerOptions o;
  o.port = 0;
  o.burst = 5;
  o.rate_per_s = 0.01;  // one request refilled every 100 s: none during this test
  auto s = ConsoleServer::start(b, o);
  ASSERT_TRUE(s) << s.error();
  httplib::Client c("127.0.0.1", (*s)->port());
  for (int i = 0; i < 5; ++i) ASSERT_EQ(c.Get("/api/status")->status, 200) << i;
  auto r = c.Get("/api/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_NE(json::parse(r->body)["error"].get<std::string>().find("too many requests"),
            std::string::npos);
}

TEST(ConsoleServerRules, OffLoopbackNeedsATokenForEverything) {
  StaticBackend b;
  ServerOptions o;
  o.port = 0;
  o.host = "0.0.0.0";
  auto refused = ConsoleServer::start(b, o);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("bind address '0.0.0.0'"), std::string::npos) << refused.error();
  o.token = "short-token";  // under 16 characters
  EXPECT_FALSE(ConsoleServer::start(b, o));
  o.token = "a-long-enough-token";
  auto s = ConsoleServer::start(b, o);
  ASSERT_TRUE(s) << s.error();
  httplib::Client c("127.0.0.1", (*s)->port());
  EXPECT_EQ(c.Get("/api/status")->status, 401);
  EXPECT_EQ(c.Get("/")->status, 401);
  EXPECT_EQ(c.Get("/api/status", {{"Authorization", "Bearer a-long-enough-token"}})->status, 200);
  EXPECT_EQ(c.Get("/api/status?token=a-long-enough-token")->status, 200);
}

TEST(ConsoleServerRules, WithoutATokenTheConsoleIsReadOnly) {
  StaticBackend b;
  ServerOptions o;
  o.port = 0;
  auto s = ConsoleServer::start(b, o);
  ASSERT_TRUE(s) << s.error();
  EXPECT_EQ((*s)->host(), "127.0.0.1");
  httplib::Client c("127.0.0.1", (*s)->port());
  EXPECT_EQ(c.Get("/api/status")->status, 200);
  auto r = c.Post("/api/action", R"({"action":"pause","who":"x"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_TRUE((*s)->actionLog().empty());
}

}  // namespace
}  // namespace procam::console
