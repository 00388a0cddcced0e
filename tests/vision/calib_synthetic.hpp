#pragma once
// Synthetic projector-camera rigs with known truth, for the calibration and triangulation tests:
// board images rendered through the camera model, and decoded projector maps made by tracing each
// camera pixel to the board and into the projector.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/calib_projector.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision::test {

ProCamRig syntheticRig();
BoardSpec syntheticBoard();  // chess 9x7, 60 mm
// Board-to-camera poses: tilted in different directions, 0.9-1.5 m away.
std::vector<Pose> syntheticBoardPoses();

// An 8-bit image of the board seen by `camera` (3x3 supersampled, Gaussian noise of `noise` grey
// levels): black and white squares, a white margin of one square, a mid-grey wall behind.
cv::Mat renderBoard(const CameraModel& camera, const BoardSpec& board, const Pose& board_to_camera,
                    double noise, std::uint64_t seed);

// Decoded maps of a board pose: every camera pixel on the printed board (one square of margin)
// gets the projector coordinate of its board point, plus Gaussian noise of `noise_px`; when
// `step` > 0 the coordinate is quantised to the centre of its `step`-pixel stripe instead.
DecodedView decodeBoard(const ProCamRig& rig, const BoardSpec& board, const Pose& board_to_camera,
                        double noise_px, int step, std::uint64_t seed);

}  // namespace procam::vision::test
