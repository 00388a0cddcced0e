// The technician's board session of hardware calibrate mode (host/hardware_technician.hpp): what
// it tells the person holding the board, that it waits for their Enter, and that it checks the
// board is really seen under the projector's white before the view goes on. The unit is the
// simulated office behind the real drivers (RigPlaneCapture over the SimUnit, the PlanRunner a
// HardwareUnit also is); "the technician" moves the simulated board when they press Enter.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <streambuf>

#include "firmware_host/daemon/hardware_technician.hpp"
#include "firmware_host/sim_unit/calibration_board_poses.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "hw/sim/installation.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

// An input whose every line is the technician pressing Enter after `on_line(n)` did what they
// do before it (n from 0); on_line returning false ends the input (EOF).
class TechnicianKeys final : public std::streambuf {
 public:
  explicit TechnicianKeys(std::function<bool(int)> on_line) : on_line_(std::move(on_line)) {}

 protected:
  int_type underflow() override {
    if (!on_line_(lines_++)) return traits_type::eof();
    setg(&enter_, &enter_, &enter_ + 1);
    return traits_type::to_int_type(enter_);
  }

 private:
  std::function<bool(int)> on_line_;
  int lines_ = 0;
  char enter_ = '\n';
};

struct Office {
  unit::SimChessboard board;
  hw::UnitDescription desc;
  std::unique_ptr<unit::SimUnit> sim;
  std::vector<unit::ProjectorBoardPoses> poses;

  Office() {
    const auto dir = std::filesystem::temp_directory_path() / "procam_hw_technician";
    std::filesystem::create_directories(dir);
    desc = hw::loadUnitFile((test::sourceDir() / "hw/units/default.yaml").string()).value();
    auto inst = hw::sim::loadInstallationFile(
                    (test::sourceDir() / "hw/installations/office1998.yaml").string())
                    .value();
    EXPECT_TRUE(unit::addSimChessboard(inst, board, dir).has_value());
    sim = unit::SimUnit::create(desc, inst).value();
    poses = unit::planBoardPoses(sim->world(), board);
  }
  void hold(int projector, int view) {
    ASSERT_TRUE(sim->world()
                    .moveObject(board.object, poses[static_cast<std::size_t>(projector)]
                                                  .board_to_world[static_cast<std::size_t>(view)])
                    .has_value());
  }
};

TEST(HardwareTechnician, AsksAgainUntilTheBoardIsSeenThenGoesOn) {
  Office office;
  ASSERT_FALSE(office.poses[0].board_to_world.empty()) << office.poses[0].reason;
  unit::RigPlaneCapture capture(*office.sim);
  int enters = 0;
  // First Enter: the board is still parked out of sight. Second: held at the planned pose.
  TechnicianKeys keys([&](int n) {
    enters = n + 1;
    if (n == 1) office.hold(0, 0);
    return n < 2;
  });
  std::istream in(&keys);
  std::ostringstream out;
  host::TechnicianOptions t;
  t.board = office.board.board;
  t.views_per_projector = 3;
  auto session = host::technicianBoardSession(capture, office.desc, t, in, out);
  ASSERT_TRUE(session.has_value()) << session.error();
  ASSERT_EQ(session->views.size(), office.desc.projectors.size());
  EXPECT_EQ(session->views[0], 3);

  auto placed = session->place(0, 0);
  ASSERT_TRUE(placed.has_value()) << placed.error() << "\n" << out.str();
  EXPECT_EQ(enters, 2);
  const std::string said = out.str();
  std::printf("%s", said.c_str());  // what the technician read
  const std::string& name = office.desc.projectors[0].name;
  // Told twice which projector and view, the second time with why it was not accepted.
  EXPECT_NE(said.find("board view 1 of 3 for projector " + name), std::string::npos) << said;
  EXPECT_NE(said.find("not found in any camera's image under " + name + "'s white"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("board found by"), std::string::npos) << said;
  // The captures went through the unit's executive: one run per look.
  EXPECT_GE(capture.runs(), 2);

  // The technician walks away (EOF): the calibration cannot go on, and says so.
  auto gone = session->place(0, 1);
  ASSERT_FALSE(gone.has_value());
  EXPECT_NE(gone.error().find("input ended"), std::string::npos) << gone.error();
}

TEST(HardwareTechnician, InstructionsFollowThePlannedTilts) {
  auto desc = hw::loadUnitFile((test::sourceDir() / "hw/units/default.yaml").string()).value();
  const vision::BoardSpec board{vision::BoardKind::kChess, {9, 6}, 70.0};
  const std::string first = host::boardInstruction(desc, board, 1, 0, 5);
  EXPECT_NE(first.find("board view 1 of 5 for projector " + desc.projectors[1].name),
            std::string::npos)
      << first;
  EXPECT_NE(first.find("square on"), std::string::npos) << first;
  EXPECT_NE(first.find("press Enter"), std::string::npos) << first;
  // unit::BoardPoseOptions' second tilt: 28 degrees about the board's horizontal axis.
  const std::string second = host::boardInstruction(desc, board, 1, 1, 5);
  EXPECT_NE(second.find("28 degrees top edge away"), std::string::npos) << second;
  for (const auto& c : desc.cameras) EXPECT_NE(second.find(c.name), std::string::npos) << second;
}

TEST(HardwareTechnician, RefusesBoardsAndViewCountsItCannotCalibrateWith) {
  auto desc = hw::loadUnitFile((test::sourceDir() / "hw/units/default.yaml").string()).value();
  struct NoCapture final : unit::PlaneCapture {
    int cams;
    explicit NoCapture(int c) : cams(c) {}
    std::expected<std::vector<std::vector<cv::Mat>>, std::string> capturePlanes(
        int, std::span<const cv::Mat>) override {
      return std::unexpected(std::string("not used"));
    }
    int cameraCount() const override { return cams; }
  } capture(static_cast<int>(desc.cameras.size()));
  std::istringstream in;
  std::ostringstream out;
  host::TechnicianOptions t;
  t.board = {vision::BoardKind::kCircles, {4, 11}, 20.0};
  auto circles = host::technicianBoardSession(capture, desc, t, in, out);
  ASSERT_FALSE(circles.has_value());
  EXPECT_NE(circles.error().find("expected a chessboard"), std::string::npos) << circles.error();
  t.board = {vision::BoardKind::kChess, {9, 6}, 70.0};
  t.views_per_projector = 2;
  auto two = host::technicianBoardSession(capture, desc, t, in, out);
  ASSERT_FALSE(two.has_value());
  EXPECT_NE(two.error().find("--views 2"), std::string::npos) << two.error();
}

}  // namespace
}  // namespace procam
