#include "tests/firmware_host/console_test_support.hpp"

#include <unistd.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "hw/sim/installation.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::console {

using nlohmann::json;

TestUnit makeUnit(unit::SimUnitOptions uopt) {
  const auto src = test::sourceDir();
  auto desc = hw::loadUnitFile((src / "hw/units/default.yaml").string());
  EXPECT_TRUE(desc) << desc.error();
  auto inst = hw::sim::loadInstallationFile((src / "hw/installations/office1998.yaml").string());
  EXPECT_TRUE(inst) << inst.error();
  for (auto& o : inst->objects)
    if (!o.path.waypoints.empty() && !o.movable) {
      o.position_mm = o.path.waypoints[0].position_mm;
      o.path = {};
    }
  TestUnit t;
  // The board's print, one folder per test process (the console tests run in parallel).
  const auto dir = std::filesystem::temp_directory_path() /
                   ("procam_console_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto b = unit::addSimChessboard(*inst, t.board, dir);
  EXPECT_TRUE(b) << b.error();
  auto sim = unit::SimUnit::create(std::move(*desc), std::move(*inst), uopt);
  EXPECT_TRUE(sim) << sim.error();
  t.sim = std::move(*sim);
  t.truth = worldCalibration(t.sim->world());
  return t;
}

unit::UnitCalibration worldCalibration(hw::sim::OfficeWorld& w) {
  unit::UnitCalibration truth;
  for (int i = 0; i < w.cameraCount(); ++i)
    truth.cameras.push_back(
        {w.camera(i).name, w.camera(i).model, w.camera(i).world_to_device, 0.0, true});
  for (int i = 0; i < w.projectorCount(); ++i)
    truth.projectors.push_back(
        {w.projector(i).name, w.projector(i).model, w.projector(i).world_to_device, 0.0, true});
  return truth;
}

std::uint32_t displayMask(const std::vector<sched::Slot>& slots) {
  std::uint32_t m = 0;
  for (std::size_t k = 0; k < slots.size(); ++k)
    if (slots[k].role == sched::SlotRole::Display) m |= 1u << k;
  return m;
}

cv::Mat decodePng(const std::string& body) {
  const std::vector<unsigned char> bytes(body.begin(), body.end());
  return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

void ConsoleSuite::startConsole() {
  unit_ = new TestUnit(makeUnit());
  ASSERT_TRUE(unit_->sim);
  SimUnitConsoleOptions co;
  co.calibration = unit_->truth;  // scans need one; the calibrate test makes its own
  co.board = unit_->board;
  auto u = SimUnitConsole::create(*unit_->sim, co);
  ASSERT_TRUE(u) << u.error();
  console_ = u->release();
  console_->start();
  ServerOptions o;
  o.port = 0;
  o.token = kToken;
  auto s = ConsoleServer::start(*console_, o);
  ASSERT_TRUE(s) << s.error();
  server_ = s->release();
  ASSERT_TRUE(eventually([] { return console_->feed().frames() > 60; }));
  ASSERT_TRUE(eventually([] { return console_->image(ImageKind::Capture, 1).has_value(); }));
}

void ConsoleSuite::stopConsole() {
  delete server_;
  delete console_;
  delete unit_;
  server_ = nullptr;
  console_ = nullptr;
  unit_ = nullptr;
}

void ConsoleApi::SetUpTestSuite() {
  startConsole();
}

void ConsoleApi::TearDownTestSuite() {
  stopConsole();
}

httplib::Client ConsoleSuite::client() {
  httplib::Client c("127.0.0.1", server_->port());
  c.set_read_timeout(20, 0);
  return c;
}

json ConsoleSuite::get(const std::string& path, int expect) {
  auto c = client();
  auto r = c.Get(path);
  EXPECT_TRUE(r) << path;
  if (!r) return {};
  EXPECT_EQ(r->status, expect) << path << ": " << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json") << path;
  return json::parse(r->body);
}

httplib::Result ConsoleSuite::post(const json& body, const std::string& token) {
  auto c = client();
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  return c.Post("/api/action", h, body.dump(), "application/json");
}

cv::Mat ConsoleSuite::picture(const std::string& path) {
  auto c = client();
  auto r = c.Get(path);
  EXPECT_TRUE(r) << path;
  if (!r) return {};
  EXPECT_EQ(r->status, 200) << path << ": " << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png") << path;
  return decodePng(r->body);
}

}  // namespace procam::console
