#pragma once
// Chessboard corners from whole grid lines rather than from each corner's neighbourhood.
//
// The corner detector (vision/calib_board.hpp) locates each corner from the few pixels around it.
// On the unit's small boards (squares 7-35 camera pixels) that leaves about 0.17 px RMS of
// error (measured against the simulated office's true projection, docs/unit_calibration.md),
// and the cameras' principal points amplify it to several pixels. But a row of corners lies on
// one straight edge between two rows of squares that runs the whole width of the board: once
// the lens distortion is removed (with the camera's current estimate) that edge is a straight
// line sampled by every pixel it crosses. This fits each such line to edge crossings found all
// along it (between the corners, one square beyond the outer ones) and puts every corner at the
// intersection of its row and column lines: the classic line-based refinement of a planar grid
// under a known distortion, iterated with the calibration that supplies the distortion.
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

// `corners`: the detection in `grey` (OpenCV's order, board.inner.width per row), in distorted
// pixels. Returns the refined corners in the same order; a line without enough edge crossings
// (shadow, blur) keeps its corners where they were.
std::vector<cv::Point2f> refineCornersAlongLines(const BoardSpec& board, const cv::Mat& grey,
                                                 const CameraModel& camera,
                                                 const std::vector<cv::Point2f>& corners);

}  // namespace procam::vision
