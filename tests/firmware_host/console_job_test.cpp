// The diagnostics console served over procamd's running job (console::JobConsole): the real job
// (host::runUnitJob, --mode run: the scan stage, then the display stage to the walking viewer
// with hidden scanning) with the console's backend handed to its display stage, read over
// loopback while it runs: the status advances, the pictures of the job's products (the model's
// depth and coverage, the display's blend masks, the viewer's view) are PNGs of the right sizes
// and not uniform, scan and calibrate answer 409 with the reason, and pause holds the
// projectors' frames (and keeps the held frames' captures from the hidden scanning) until resume.
// Then procamd itself: the flag's --help line, its refusal in other modes, and a short job with
// the console served and stopped at its end.
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "firmware_host/console/console_server.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/sim_job/job_console.hpp"
#include "firmware_host/sim_job/unit_job.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/office_world.hpp"
#include "render/egl_context.hpp"
#include "tests/firmware_host/console_test_support.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::console {
namespace {

using nlohmann::json;

class ConsoleJob : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("procam_console_job_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    unit_ = (test::sourceDir() / "hw/units/default.yaml").string();
    inst_ = (test::sourceDir() / "hw/installations/office1998.yaml").string();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  // The office's true devices as a calibration file (what a perfect calibrate stage gives).
  std::string trueCalibration() {
    auto inst = hw::sim::loadInstallationFile(inst_);
    EXPECT_TRUE(inst) << inst.error();
    if (!inst) return "";
    auto world = hw::sim::OfficeWorld::create(*inst);
    EXPECT_TRUE(world) << world.error();
    if (!world) return "";
    const unit::UnitCalibration calib = worldCalibration(**world);
    const auto path = dir_ / "true_calibration.yml";
    auto w = unit::writeUnitCalibration(path, calib, "default");
    EXPECT_TRUE(w) << w.error();
    return path.string();
  }

  std::filesystem::path dir_;
  std::string unit_, inst_;
};

json getJson(int port, const std::string& path) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(20, 0);
  auto r = c.Get(path);
  EXPECT_TRUE(r) << path;
  if (!r) return {};
  EXPECT_EQ(r->status, 200) << path << ": " << r->body;
  return json::parse(r->body);
}

httplib::Result postAction(int port, const json& body) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(20, 0);
  return c.Post("/api/action", {{"Authorization", std::string("Bearer ") + kToken}}, body.dump(),
                "application/json");
}

// The picture over HTTP, decoded (empty when it is not there).
cv::Mat picture(int port, const std::string& path) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(20, 0);
  auto r = c.Get(path);
  if (!r || r->status != 200) return {};
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png") << path;
  return decodePng(r->body);
}

double spread(const cv::Mat& img) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img.reshape(1), mean, sd);
  return sd[0];
}

TEST_F(ConsoleJob, ServesTheRunningJobsFiguresAndProducts) {
  if (auto egl = render::EglContext::create(); !egl)
    GTEST_SKIP() << "no EGL (the job's display needs it): " << egl.error();
  auto desc = hw::loadUnitFile(unit_);
  ASSERT_TRUE(desc) << desc.error();
  const hw::UnitDescription unit = *desc;
  auto backend = JobConsole::create(std::move(*desc));
  ASSERT_TRUE(backend) << backend.error();
  JobConsole& jc = **backend;
  ServerOptions so;
  so.port = 0;
  so.token = kToken;
  auto server = ConsoleServer::start(jc, so);
  ASSERT_TRUE(server) << server.error();
  const int port = (*server)->port();

  host::UnitJobOptions job;
  job.unit_file = unit_;
  job.installation_file = inst_;
  job.out_dir = dir_ / "out";
  job.mode = host::JobMode::Run;
  job.calibration_file = trueCalibration();
  job.run_frames = 240;
  job.move_board = false;  // the office's events are procamd_job_test's
  job.knock_projector = false;
  job.live_console = &jc;

  // Before the display stage: the plan and the unit's devices, no figures yet.
  json s = getJson(port, "/api/status");
  EXPECT_EQ(s["mode"], "starting") << s.dump();
  EXPECT_EQ(s["frames"], 0);
  EXPECT_EQ(s["projectors"].size(), unit.projectors.size());
  EXPECT_EQ(getJson(port, "/api/plan")["slots_per_frame"], 24);

  std::atomic<int> rc{-1};
  // Joined on every way out of the test (a failed ASSERT too), not left to terminate().
  std::jthread runner([&] { rc = host::runUnitJob(job); });
  auto frames = [&] { return getJson(port, "/api/status")["frames"].get<std::int64_t>(); };
  ASSERT_TRUE(eventually([&] { return frames() > 0 || rc >= 0; }, 600)) << "no figures";
  const std::int64_t first = frames();
  EXPECT_LT(first, job.run_frames) << "the first figures came before the run ended";
  s = getJson(port, "/api/status");
  EXPECT_EQ(s["mode"], "hidden") << s.dump();
  EXPECT_TRUE(s["progress"].get<std::string>().starts_with("job display: frame")) << s.dump();
  EXPECT_TRUE(s["viewer"].get<bool>());

  // What the job cannot do while it runs, with the reason.
  auto scan = postAction(port, {{"action", "scan"}, {"who", "ana"}});
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan->status, 409);
  EXPECT_NE(json::parse(scan->body)["error"].get<std::string>().find(
                "scan: the running job scans hidden in every frame"),
            std::string::npos)
      << scan->body;
  auto calib = postAction(port, {{"action", "calibrate"}, {"who", "ana"}});
  ASSERT_TRUE(calib);
  EXPECT_EQ(calib->status, 409) << calib->body;
  auto tp = postAction(
      port, {{"action", "test_pattern"}, {"projector", 1}, {"pattern", "grid"}, {"who", "ana"}});
  ASSERT_TRUE(tp);
  EXPECT_EQ(tp->status, 409) << tp->body;

  // Pause: every projector holds its frame, and those frames' captures stay out of the job's
  // hidden scanning; resume composes again.
  auto pause = postAction(port, {{"action", "pause"}, {"who", "ana"}});
  ASSERT_TRUE(pause);
  EXPECT_EQ(pause->status, 200) << pause->body;
  const auto projectors = unit.projectors.size();
  EXPECT_TRUE(eventually([&] { return jc.heldFrames() >= 3 * projectors || rc >= 0; }));
  EXPECT_EQ(getJson(port, "/api/status")["mode"], "paused");
  auto resume = postAction(port, {{"action", "resume"}, {"who", "ana"}});
  ASSERT_TRUE(resume);
  EXPECT_EQ(resume->status, 200) << resume->body;
  EXPECT_GE(jc.heldFrames(), 3 * projectors);

  // The status advances while the job runs.
  EXPECT_TRUE(eventually([&] { return frames() > first; })) << "frames stayed at " << first;

  // The job's products as pictures.
  // The first eye images of the run can be black (nothing drawn yet): wait for a drawn one.
  cv::Mat view;
  ASSERT_TRUE(eventually([&] {
    view = picture(port, "/api/image/view/0");
    return (!view.empty() && spread(view) > 5.0) || rc >= 0;
  }));
  ASSERT_FALSE(view.empty());
  EXPECT_EQ(view.size(), cv::Size(320, 240)) << "the job's eye image";
  EXPECT_GT(spread(view), 5.0) << "the test card is not a flat picture";
  for (int c = 0; c < static_cast<int>(unit.cameras.size()); ++c) {
    const auto cs = std::to_string(c);
    for (const char* kind : {"depth", "columns", "capture"}) {
      const cv::Mat img = picture(port, std::string("/api/image/") + kind + "/" + cs);
      ASSERT_FALSE(img.empty()) << kind << " " << c;
      EXPECT_EQ(img.cols, unit.cameras[static_cast<std::size_t>(c)].width) << kind << " " << c;
      EXPECT_EQ(img.rows, unit.cameras[static_cast<std::size_t>(c)].height) << kind << " " << c;
      EXPECT_GT(spread(img), 1.0) << kind << " " << c << " is uniform";
    }
  }
  int blended = 0, partly_covered = 0;
  for (int j = 0; j < static_cast<int>(projectors); ++j) {
    const auto& p = unit.projectors[static_cast<std::size_t>(j)];
    const cv::Mat cover = picture(port, "/api/image/coverage/" + std::to_string(j));
    ASSERT_FALSE(cover.empty()) << "coverage " << j;
    EXPECT_EQ(cover.size(), cv::Size(p.width, p.height)) << "coverage " << j;
    EXPECT_GT(cv::countNonZero(cover), 0) << "coverage " << j;
    partly_covered += spread(cover) > 1.0;
    const cv::Mat blend = picture(port, "/api/image/blend/" + std::to_string(j));
    if (blend.empty()) continue;  // a projector the display leaves dark
    EXPECT_EQ(blend.size(), cv::Size(p.width, p.height)) << "blend " << j;
    // A projector whose light overlaps no other's (wall_south, whose beam no camera sees, at
    // times) has a uniform mask; the overlapping ones ramp.
    blended += spread(blend) > 1.0;
  }
  EXPECT_GE(blended, 3) << "the office's projectors overlap: at least three masks ramp";
  EXPECT_GE(partly_covered, 3) << "the cameras see part of each wall projector's light";

  runner.join();
  EXPECT_EQ(rc, 0) << "the job ran to its end";
  EXPECT_GE(frames(), job.run_frames - 30) << "diagnostics run every 30 frames";
  EXPECT_EQ(jc.heldFrames() % projectors, 0u) << "a frame is held by every projector or by none";
  EXPECT_GT(jc.withheldCaptures(), 0u) << "the held frames' captures stayed out of the scanning";
  std::printf(
      "console over the job: first figures at frame %lld, last at %lld; %llu projector "
      "frames held, %llu captures withheld; %d blend masks, %d partly covered\n",
      static_cast<long long>(first), static_cast<long long>(frames()),
      static_cast<unsigned long long>(jc.heldFrames()),
      static_cast<unsigned long long>(jc.withheldCaptures()), blended, partly_covered);
  jc.finish("done");
  EXPECT_EQ(getJson(port, "/api/status")["mode"], "finished");
  EXPECT_EQ(postAction(port, {{"action", "pause"}, {"who", "ana"}})->status, 409);
  (*server)->stop();
}

TEST_F(ConsoleJob, ProcamdServesTheConsoleDuringRunAndStopsAtTheEnd) {
  const std::string procamd = PROCAMD_BIN;
  auto help = test::runCommand(procamd + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(
      std::regex_search(help.out, std::regex("--console HOST:PORT[^\n]*in --mode run and all while "
                                             "the job runs")))
      << help.out;
  const std::string base = procamd + " --unit " + unit_ + " --installation " + inst_;
  auto wrong_mode = test::runCommand(base + " --simulate --mode scan --calib x.yml --console " +
                                     "127.0.0.1:0 --out " + (dir_ / "o1").string());
  EXPECT_EQ(wrong_mode.exit_code, 2);
  EXPECT_NE(wrong_mode.out.find("procamd: --console with --mode scan: the console is served in "
                                "--mode console, run and all"),
            std::string::npos)
      << wrong_mode.out;
  auto bad_address = test::runCommand(base + " --simulate --mode run --console nowhere --calib " +
                                      trueCalibration() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(bad_address.exit_code, 2);
  EXPECT_NE(bad_address.out.find("--console 'nowhere': expected HOST:PORT"), std::string::npos)
      << bad_address.out;
  if (auto egl = render::EglContext::create(); !egl)
    GTEST_SKIP() << "no EGL (the job's display needs it): " << egl.error();
  auto run = test::runCommand(base + " --simulate --mode run --frames 60 --console 127.0.0.1:0 " +
                              "--console-token " + kToken + " --calib " + trueCalibration() +
                              " --out " + (dir_ / "o3").string());
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(std::regex_search(
      run.out, std::regex("console on http://127\\.0\\.0\\.1:[1-9][0-9]*/ \\(token set\\) while "
                          "the job runs")))
      << run.out;
  const auto served = run.out.find("console on http://");
  const auto done = run.out.find("procamd: done in");
  const auto stopped = run.out.find("procamd: console stopped");
  ASSERT_NE(stopped, std::string::npos) << run.out;
  EXPECT_LT(served, done) << "served before the job, stopped after it";
  EXPECT_LT(done, stopped) << run.out;
}

}  // namespace
}  // namespace procam::console
