#pragma once
// Where a chessboard may be held for a unit's calibration: the rules the simulated technician
// plans its poses by and the real technician is told (hardware mode's instructions), so both
// hold the board the same way.
#include <vector>

#include <opencv2/core.hpp>

namespace procam::unit {

struct BoardPoseOptions {
  int views_per_projector = 5;
  double image_margin_px = 8;    // the printed board stays this far inside each camera image
  double min_corner_gap_px = 8;  // adjacent corners at least this far apart in a camera
  double max_incidence_deg = 65;
  // Tilts (degrees about the board's x then y axis) away from the pose facing between the
  // projector and the cameras: Zhang's method needs boards that are not parallel.
  std::vector<cv::Vec2d> tilts{{0, 0},   {28, 0},    {-28, 0},  {0, 28},  {0, -28},
                               {20, 20}, {-20, -20}, {20, -20}, {-20, 20}};
};

}  // namespace procam::unit
