#pragma once
// The printed chessboard a technician holds up in the simulated office while the unit calibrates:
// a movable, textured quad added to an installation. Its object frame is the board model's frame
// (vision::BoardSpec: origin at the first inner corner, x along the columns, y along the rows,
// z = 0 on the print), so a pose given to OfficeWorld::moveObject is exactly board -> world.
#include <expected>
#include <filesystem>
#include <string>

#include "hw/sim/installation.hpp"
#include "vision/calib_board.hpp"
#include "vision/camera_model.hpp"

namespace procam::unit {

struct SimChessboard {
  // 9 x 6 inner corners of 70 mm: a 700 x 490 mm print, about the size of the office's white
  // board, seen 80-150 camera pixels wide from the ceiling.
  vision::BoardSpec board{vision::BoardKind::kChess, {9, 6}, 70.0};
  std::string object = "calib_board";
  double border_squares = 1.0;  // white paper around the squares (the detector wants a quiet zone)
  int texels_per_square = 16;
  double black = 0.06;   // reflectance of printed black relative to the paper (toner is not 0)
  double albedo = 0.85;  // the paper
};

// Adds the board to `inst` as a movable object parked outside the room (behind the south wall,
// where no device sees it), and writes its texture PNG into `texture_dir`. Fails when the name
// is taken, the board is not a chessboard, or the PNG cannot be written.
std::expected<void, std::string> addSimChessboard(hw::sim::Installation& inst,
                                                  const SimChessboard& board,
                                                  const std::filesystem::path& texture_dir);

// Where addSimChessboard parks the board (board -> world): out of every device's sight.
vision::Pose parkedBoardPose(const hw::sim::Installation& inst);

}  // namespace procam::unit
