#pragma once
// The technician at a real unit: procamd --mode calibrate without --simulate asks a person to hold
// the chessboard, one view at a time. For each view it says on `out` which projector must light
// the board and how to hold it (what makes a good view is what the simulated technician's poses
// are planned by, unit/calibration_board_poses.hpp: the whole board inside the cameras' images
// with a margin, its squares large enough to resolve, facing between the projector and the
// cameras, tilted differently at every view because Zhang's method needs boards that are not
// parallel), waits for a line on `in` (Enter; stdin in procamd), then shows white on that projector
// through the unit and looks for the board in every camera's capture. When no camera finds it, it
// says why (the detector's reason per camera) and asks again; the view goes on when at least one
// camera sees the whole board. The input ending (EOF) ends the calibration with an error.
#include <iosfwd>
#include <string>
#include <vector>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/unit/plane_capture.hpp"
#include "hw/unit_description.hpp"
#include "vision/calib_board.hpp"

namespace procam::host {

struct TechnicianOptions {
  vision::BoardSpec board;
  int views_per_projector = 5;
  int max_attempts = 0;  // per view before giving up (0: ask until the board is found or EOF)
};

// The session; `capture`, `in` and `out` must outlive it. Refuses a board that is not a
// chessboard (the calibration's corner refinement needs one) or views outside 3..9.
std::expected<unit::BoardSession, std::string> technicianBoardSession(
    unit::PlaneCapture& capture, const hw::UnitDescription& unit, const TechnicianOptions& options,
    std::istream& in, std::ostream& out);

// What to tell the technician for view `view` (0-based) of `views` for projector `projector`.
std::string boardInstruction(const hw::UnitDescription& unit, const vision::BoardSpec& board,
                             int projector, int view, int views);

}  // namespace procam::host
