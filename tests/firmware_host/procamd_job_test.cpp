// procamd's simulated job as a user runs it. The calibration is written from the simulation's
// true devices (what a perfect calibrate stage would give) so the test checks the scan and run
// stages on their own; the calibrate stage's accuracy is unit_calibration_test's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "hw/sim/installation.hpp"
#include "hw/sim/office_world.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::test {
namespace {

const std::string kProcamd = PROCAMD_BIN;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ProcamdJob : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("procamd_job_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    unit_ = (sourceDir() / "hw/units/default.yaml").string();
    inst_ = (sourceDir() / "hw/installations/office1998.yaml").string();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  // The true devices of the office as a calibration file.
  std::string trueCalibration() {
    auto inst = hw::sim::loadInstallationFile(inst_);
    EXPECT_TRUE(inst) << inst.error();
    auto world = hw::sim::OfficeWorld::create(*inst);
    EXPECT_TRUE(world) << world.error();
    unit::UnitCalibration calib;
    for (int i = 0; i < (*world)->cameraCount(); ++i)
      calib.cameras.push_back({(*world)->camera(i).name, (*world)->camera(i).model,
                               (*world)->camera(i).world_to_device, 0.0, true});
    for (int j = 0; j < (*world)->projectorCount(); ++j)
      calib.projectors.push_back({(*world)->projector(j).name, (*world)->projector(j).model,
                                  (*world)->projector(j).world_to_device, 0.0, true});
    const auto path = dir_ / "true_calibration.yml";
    auto w = unit::writeUnitCalibration(path, calib, "default");
    EXPECT_TRUE(w) << w.error();
    return path.string();
  }
  std::string base() const { return kProcamd + " --unit " + unit_ + " --installation " + inst_; }

  std::filesystem::path dir_;
  std::string unit_, inst_;
};

TEST_F(ProcamdJob, BadInputIsRefusedWithOneMessageAndNothingWritten) {
  const auto out = dir_ / "out";
  auto no_calib = runCommand(base() + " --simulate --mode scan --out " + out.string());
  EXPECT_EQ(no_calib.exit_code, 2) << no_calib.out;
  EXPECT_NE(no_calib.out.find("--mode scan needs --calib FILE"), std::string::npos);
  auto bad_mode = runCommand(base() + " --simulate --mode dance");
  EXPECT_EQ(bad_mode.exit_code, 2);
  EXPECT_NE(bad_mode.out.find("--mode 'dance'"), std::string::npos) << bad_mode.out;
  auto bad_frames = runCommand(base() + " --simulate --frames 7");
  EXPECT_EQ(bad_frames.exit_code, 2);
  EXPECT_NE(bad_frames.out.find("--frames '7'"), std::string::npos) << bad_frames.out;
  auto bad_console = runCommand(base() + " --simulate --mode console --console nowhere");
  EXPECT_EQ(bad_console.exit_code, 2);
  EXPECT_NE(bad_console.out.find("expected HOST:PORT"), std::string::npos) << bad_console.out;
  // A calibration file that is not one: named, and nothing is written.
  const auto junk = dir_ / "junk.yml";
  std::ofstream(junk) << "%YAML:1.0\ncameras: 3\n";
  auto bad_calib = runCommand(base() + " --simulate --mode run --calib " + junk.string() +
                              " --out " + out.string());
  EXPECT_EQ(bad_calib.exit_code, 2) << bad_calib.out;
  EXPECT_NE(bad_calib.out.find(junk.string()), std::string::npos) << bad_calib.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ProcamdJob, RunFollowsTheBoardAndTheViewerSeesTheDesiredImage) {
  const std::string calib = trueCalibration();
  const auto out = dir_ / "out";
  // The free clock: the figures below are the office's and the pipeline's, the same every run
  // (on the charged clock they would hang on how fast the machine running the test is).
  auto r = runCommand(base() + " --simulate --clock free --mode run --calib " + calib +
                      " --frames 420 --render-every 30 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Progress as counts in a pipe: the scan's projectors (all five calibrated in the true
  // calibration), then the run's frames, to 100 %.
  EXPECT_NE(r.out.find("[scan] projector 1 of 5 (20 %)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[run] frame 420 of 420 (100 %)"), std::string::npos) << r.out;
  for (const char* f : {"report.md", "model.ply", "slot_timeline.png", "latency_histogram.png",
                        "viewer_0_corrected.png", "overlap.png", "depth_error_cam_left.png"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const std::string report = slurp(out / "report.md");
  std::printf("%s\n", report.c_str());  // the figures, in the test log
  EXPECT_NE(report.find("all timing invariants (I1-I7) hold"), std::string::npos) << report;
  EXPECT_NE(report.find("display frames missed: 0"), std::string::npos) << report;
  // Each walk row: | frame | (x, y, z) | corrected | shown | shown's age | uncorrected |
  // covered | on/off |
  const std::regex row(
      R"(\| (\d+) \| \([^)]*\) \| ([0-9.]+) \| ([0-9.]+) \| (\d+) \| ([0-9.]+) \| \d+ \| ([0-9.]+) \|)");
  int rows = 0;
  for (auto it = std::sregex_iterator(report.begin(), report.end(), row);
       it != std::sregex_iterator(); ++it, ++rows) {
    const double corrected = std::stod((*it)[2]), shown = std::stod((*it)[3]);
    const double uncorrected = std::stod((*it)[5]);
    EXPECT_GE(corrected, 28.0) << it->str();
    // The picture shown was drawn for an earlier eye position: no better than a fresh one.
    EXPECT_GE(shown, 28.0) << it->str();
    EXPECT_LE(shown, corrected + 0.2) << it->str();
    EXPECT_LE(std::stoi((*it)[4]), std::stoi((*it)[1])) << "drawn before the run: " << it->str();
    EXPECT_LT(uncorrected, corrected) << it->str();
    EXPECT_LT(std::stod((*it)[6]), 1.0) << "scanning visible: " << it->str();
  }
  EXPECT_GE(rows, 2) << report;
  EXPECT_NE(report.find("Model correct again"), std::string::npos) << report;
}

}  // namespace
}  // namespace procam::test
