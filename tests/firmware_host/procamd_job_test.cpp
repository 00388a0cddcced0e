// procamd's simulated job as a user runs it. The calibration is written from the simulation's
// true devices (what a perfect calibrate stage would give) so the test checks the scan and run
// stages on their own; the calibrate stage's accuracy is unit_calibration_test's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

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

// The groups of the first match of `pattern` in the report, as numbers; empty when the report
// has no such line (the caller asserts the count, so a changed line fails, never passes).
std::vector<double> figures(const std::string& report, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(report, m, std::regex(pattern))) return {};
  std::vector<double> out;
  for (std::size_t i = 1; i < m.size(); ++i) out.push_back(std::stod(m[i]));
  return out;
}

// model.ply as procamd writes it (binary little-endian, float x y z, uchar-counted int faces).
struct Ply {
  std::vector<cv::Vec3f> vertices;
  std::size_t faces = 0;
  bool well_formed = false;  // header as expected, every face a triangle of valid indices
};
Ply readPly(const std::filesystem::path& path) {
  Ply ply;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t vertices = 0;
  std::vector<std::string> properties;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string a, b;
    words >> a >> b;
    if (a == "element" && b == "vertex") words >> vertices;
    if (a == "element" && b == "face") words >> ply.faces;
    if (a == "property") properties.push_back(line);
  }
  if (properties != std::vector<std::string>{"property float x", "property float y",
                                             "property float z",
                                             "property list uchar int vertex_indices"})
    return ply;
  ply.vertices.resize(vertices);
  in.read(reinterpret_cast<char*>(ply.vertices.data()),
          static_cast<std::streamsize>(vertices * sizeof(cv::Vec3f)));
  if (!in) return ply;
  for (std::size_t f = 0; f < ply.faces; ++f) {
    std::uint8_t n = 0;
    std::int32_t idx[3];
    if (!in.read(reinterpret_cast<char*>(&n), 1) || n != 3 ||
        !in.read(reinterpret_cast<char*>(idx), sizeof idx))
      return ply;
    for (std::int32_t i : idx)
      if (i < 0 || static_cast<std::size_t>(i) >= vertices) return ply;
  }
  ply.well_formed = in.peek() == std::char_traits<char>::eof();
  return ply;
}

// The figures docs/procamd.md publishes for this run ("With the true devices as calibration"),
// measured the same on every run (the free clock and the simulation's seeds: identical reports
// but for wall times, the same model.ply byte for byte). Errors and frame counts until an event
// are held at 1.5 times; PSNR, 20 log10 of an RMS error, at the published figure less
// 20 log10(1.5) = 3.5 dB, which is the RMS error 1.5 times over.
constexpr double kMargin = 1.5;
constexpr double kDepthRmsMm = 2.2;        // board, desk and north wall, both cameras: 1.4-2.2
constexpr double kBoardRecoveredMm = 1.4;  // the model's RMS on the moved board, recovered
constexpr double kBoardModelledFrames = 59, kBoardDisplayedFrames = 60;
constexpr double kAutocalibratedFrames = 131, kPsnrBackFrames = 133;
constexpr double kKnockDeg = 1.0;          // the job's knock: recovered as 1.00 degree
constexpr double kCorrectedPsnrDb = 34.7;  // the walk's probes: 34.7-34.9 dB
constexpr double kShownPsnrDb = 31.7;      // the picture shown at them: 31.7-33.4 dB
constexpr double kOutsideRoomMm = 14.5;    // the farthest model vertex outside the room's box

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
  auto inst = hw::sim::loadInstallationFile(inst_);
  ASSERT_TRUE(inst) << inst.error();
  const auto projectors = static_cast<double>(inst->projectors.size());
  const auto cameras = static_cast<double>(inst->cameras.size());

  const auto displayed = figures(report, R"((\d+) frames displayed)");
  ASSERT_EQ(displayed.size(), 1u) << report;
  EXPECT_EQ(displayed[0], 420);

  // Timing. The plan's static check (I1-I7) first; then what the run did, all on the free
  // clock, where nothing is late: every trigger fired in time, every frame presented by every
  // projector, every capture matched.
  EXPECT_NE(report.find("all timing invariants (I1-I7) hold"), std::string::npos) << report;
  const auto ran =
      figures(report, R"((\d+) frames in (\d+) executive runs; (\d+) triggers, (\d+) late, )"
                      R"((\d+) skipped; (\d+) frames skipped by a late real-time thread)");
  ASSERT_EQ(ran.size(), 6u) << report;
  const double frames = ran[0], triggers = ran[2];
  EXPECT_EQ(ran[3], 0) << "late triggers";
  EXPECT_EQ(ran[4], 0) << "triggers of skipped frames";
  EXPECT_EQ(ran[5], 0) << "frames skipped";
  const auto display = figures(
      report, R"(Display: (\d+) projector frames presented, (\d+) repeated because none was )"
              R"(ready \(display frames missed: (\d+)\), (\d+) refused)");
  ASSERT_EQ(display.size(), 4u) << report;
  EXPECT_EQ(display[0], frames * projectors) << "presents";
  EXPECT_EQ(display[1], 0) << "repeats";
  EXPECT_EQ(display[2], 0) << "display frames missed";
  EXPECT_EQ(display[3], 0) << "refused";
  const auto cap =
      figures(report, R"(Captures: (\d+), (\d+) valid; invalid: (\d+) before lock, (\d+) )"
                      R"(late, (\d+) unmatched; (\d+) missed triggers, (\d+) sequence drops)");
  ASSERT_EQ(cap.size(), 7u) << report;
  EXPECT_EQ(cap[0], triggers) << "a capture for every trigger";
  EXPECT_EQ(cap[1] + cap[2] + cap[3] + cap[4], cap[0]) << "captures by outcome";
  EXPECT_EQ(cap[3], 0) << "late captures";
  EXPECT_EQ(cap[4], 0) << "unmatched captures";
  EXPECT_EQ(cap[5], 0) << "missed triggers";
  EXPECT_EQ(cap[6], 0) << "sequence drops";
  // The display run's task table: no overrun, slip or deferred run, and the real-time hand-off
  // ran on every frame displayed.
  const std::regex task(R"(\| (\w+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \| [0-9.]+ \|)");
  const std::string tasks = report.substr(report.find("Tasks of the display stage's runs"));
  int task_rows = 0;
  for (auto it = std::sregex_iterator(tasks.begin(), tasks.end(), task);
       it != std::sregex_iterator(); ++it, ++task_rows) {
    EXPECT_EQ((*it)[3], "0") << "overruns: " << it->str();
    EXPECT_EQ((*it)[4], "0") << "slips: " << it->str();
    EXPECT_EQ((*it)[5], "0") << "deferred: " << it->str();
    if ((*it)[1] == "present") {
      EXPECT_EQ(std::stod((*it)[2]), displayed[0]) << it->str();
    }
  }
  EXPECT_GE(task_rows, 6) << tasks;

  // Hidden scanning while displaying. Every camera sees every projector here (10 maps), a
  // projector's set is its 22 frames of the 110-frame plan, and the first frames wait for the
  // frame lock: the 420 frames hold 3 or 4 whole passes of each projector's 22 frames wherever
  // the run starts in the plan, so 3 to 4 sets a pair.
  const auto hidden =
      figures(report, R"((\d+) captures decoded, (\d+) invalid ones rejected, (\d+) code sets )"
                      R"(completed, (\d+) restarted; (\d+) captures dropped)");
  ASSERT_EQ(hidden.size(), 5u) << report;
  EXPECT_LE(hidden[0] + hidden[1], cameras * displayed[0]) << "more captures than were made";
  EXPECT_LE(hidden[1], cap[2]) << "rejected: only the invalid (before the lock) ones";
  EXPECT_GE(hidden[2], 3 * cameras * projectors) << "code sets completed";
  EXPECT_LE(hidden[2], 4 * cameras * projectors) << "code sets completed";
  EXPECT_EQ(hidden[3], 0) << "sets restarted";
  EXPECT_EQ(hidden[4], 0) << "captures dropped waiting for the decode task";

  // The model against the simulation's truth, per surface, as the job measured it.
  const std::regex depth(R"(\| (cam_\w+) \| ([\w.]+) \| (\d+) \| -?[0-9.]+ \| ([0-9.]+) \|)");
  int depth_rows = 0;
  for (auto it = std::sregex_iterator(report.begin(), report.end(), depth);
       it != std::sregex_iterator(); ++it) {
    const std::string surface = (*it)[2];
    if (surface != "board.face" && surface != "desk.top" && surface != "room.wall_north") continue;
    ++depth_rows;
    EXPECT_LE(std::stod((*it)[4]), kMargin * kDepthRmsMm) << it->str();
  }
  EXPECT_EQ(depth_rows, 6) << "board, desk and north wall for both cameras\n" << report;
  // model.ply: the mesh the report names, well formed, no vertex outside the room's walls, floor
  // and ceiling (the box of the installation's room) by more than the published figure allows.
  const auto triangles = figures(report, R"(mesh of (\d+) triangles)");
  ASSERT_EQ(triangles.size(), 1u) << report;
  const Ply ply = readPly(out / "model.ply");
  EXPECT_TRUE(ply.well_formed);
  EXPECT_EQ(static_cast<double>(ply.faces), triangles[0]);
  EXPECT_GT(ply.vertices.size(), 10000u);
  double outside = 0;
  for (const cv::Vec3f& v : ply.vertices)
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(v[k]));
      outside = std::max({outside, -static_cast<double>(v[k]), v[k] - inst->room.size_mm[k]});
    }
  std::printf("model.ply: %zu vertices, %zu triangles, at most %.1f mm outside the room\n",
              ply.vertices.size(), ply.faces, outside);
  EXPECT_LE(outside, kMargin * kOutsideRoomMm);

  // The viewer: each walk row | frame | (x, y, z) | corrected | shown | shown's age |
  // uncorrected | covered | on/off |.
  const std::regex row(
      R"(\| (\d+) \| \([^)]*\) \| ([0-9.]+) \| ([0-9.]+) \| (\d+) \| ([0-9.]+) \| \d+ \| ([0-9.]+) \|)");
  int rows = 0;
  for (auto it = std::sregex_iterator(report.begin(), report.end(), row);
       it != std::sregex_iterator(); ++it, ++rows) {
    const double corrected = std::stod((*it)[2]), shown = std::stod((*it)[3]);
    const double uncorrected = std::stod((*it)[5]);
    EXPECT_GE(corrected, kCorrectedPsnrDb - 20 * std::log10(kMargin)) << it->str();
    // The picture shown was drawn for an earlier eye position (31.7 and 33.4 dB, 8 and 15
    // frames old): no better than a fresh one.
    EXPECT_GE(shown, kShownPsnrDb - 20 * std::log10(kMargin)) << it->str();
    EXPECT_LE(shown, corrected + 0.2) << it->str();
    EXPECT_LE(std::stoi((*it)[4]), std::stoi((*it)[1])) << "drawn before the run: " << it->str();
    EXPECT_LT(uncorrected, corrected) << it->str();
    EXPECT_LT(std::stod((*it)[6]), 1.0) << "scanning visible: " << it->str();
  }
  EXPECT_GE(rows, 2) << report;

  // Following the office: the moved board modelled and displayed again, the knocked projector
  // found and re-posed by the knock itself, and the viewer's PSNR back within 1 dB.
  const auto board =
      figures(report, R"(Model correct again \(board RMS ([0-9.]+) mm\) after (\d+) )"
                      R"(frames; the display showed the new surface (\d+) frames)");
  ASSERT_EQ(board.size(), 3u) << report;
  EXPECT_LE(board[0], kMargin * kBoardRecoveredMm);
  EXPECT_LE(board[1], kMargin * kBoardModelledFrames);
  EXPECT_LE(board[2], kMargin * kBoardDisplayedFrames);
  const auto knock = figures(report, R"(autocalibration after (\d+) frames \(pose change )"
                                     R"(([0-9.]+) degree)");
  ASSERT_EQ(knock.size(), 2u) << report;
  EXPECT_LE(knock[0], kMargin * kAutocalibratedFrames);
  // Printed to 0.01 degree: the recovered turn is the knock to the last digit shown.
  EXPECT_NEAR(knock[1], kKnockDeg, 0.01);
  const auto back = figures(report, R"(within 1 dB of it after (\d+) frames)");
  ASSERT_EQ(back.size(), 1u) << report;
  EXPECT_LE(back[0], kMargin * kPsnrBackFrames);
}

}  // namespace
}  // namespace procam::test
