#pragma once
// The technician of the simulated office: where to hold the chessboard so that the projector
// being calibrated lights all of it and the cameras see all of it. This, and the final error
// report, are the only places the unit's calibration touches the simulation's truth: the poses
// are computed from the true device geometry and the scene (occlusion), the way a person would
// look at where each projector's light falls in the cameras' views.
#include <string>
#include <vector>

#include "firmware_host/rig_calibration/board_pose_rules.hpp"
#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "hw/sim/office_world.hpp"
#include "vision/camera_model.hpp"

namespace procam::unit {

struct ProjectorBoardPoses {
  std::vector<vision::Pose> board_to_world;
  std::vector<std::vector<bool>> seen_by;  // [pose][camera]: whole board inside that camera
  std::string reason;                      // why no pose was found (when board_to_world is empty)
};

// Poses for the cameras' lenses alone: the board close to a camera, in every part of its image,
// tilted, lit whole by one projector's white frame (no codes needed, so one capture each).
struct IntrinsicsBoardPose {
  vision::Pose board_to_world;
  int camera = 0;     // the camera it was planned for (others may see it too)
  int projector = 0;  // the projector whose white frame lights it
};

// Up to `per_camera` poses for each camera. The board must be parked while this runs.
std::vector<IntrinsicsBoardPose> planIntrinsicsPoses(const hw::sim::OfficeWorld& world,
                                                     const SimChessboard& board, int per_camera = 9,
                                                     const BoardPoseOptions& options = {});

// One entry per projector of the world. The board object must be parked (not in the room) while
// this runs, so that it does not occlude itself.
std::vector<ProjectorBoardPoses> planBoardPoses(const hw::sim::OfficeWorld& world,
                                                const SimChessboard& board,
                                                const BoardPoseOptions& options = {});

}  // namespace procam::unit
