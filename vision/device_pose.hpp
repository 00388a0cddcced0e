#pragma once
// Relating several devices: two camera-projector pairs through a board pose both cameras see, and
// two cameras through one projector's codes (camera pixels with equal codes see the same surface
// point).
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/camera_model.hpp"

namespace procam::vision {

// The rigid transform with X_b = R X_a + T that best maps points a onto points b in the least
// squares sense (Arun, Huang & Blostein 1987, with Umeyama's reflection fix). Needs 3 points not
// on one line.
std::expected<Pose, std::string> rigidTransformFromPoints(const std::vector<cv::Vec3d>& a,
                                                          const std::vector<cv::Vec3d>& b);

// Camera A to camera B from the same board poses seen by both (board_to_a[i] and board_to_b[i]
// describe one physical pose): the board's corners in both frames, over all poses, give one
// least-squares transform.
std::expected<Pose, std::string> relateThroughBoard(const BoardSpec& board,
                                                    const std::vector<Pose>& board_to_a,
                                                    const std::vector<Pose>& board_to_b);

// Everything of pair B expressed from pair A's camera, given camera A -> camera B.
struct PairRelation {
  Pose camA_to_camB, camA_to_projB, projA_to_projB, projA_to_camB;
};
PairRelation relatePairs(const ProCamRig& a, const ProCamRig& b, const Pose& camA_to_camB);

// Code cells seen by both cameras: for each projector cell (cell_px projector pixels square) the
// mean of A's 3D points (camera-A frame) and the mean of B's pixels that decoded into it.
struct CodeCorrespondence {
  cv::Vec3d point_a;  // mm, camera A frame
  cv::Point2d pixel_b;
  int count_a = 0, count_b = 0;
};
// points_a: CV_32FC3 organised map triangulated from camera A with the projector (NaN invalid);
// col_b/row_b: camera B's decoded maps of the same projector (CV_32F, NaN invalid).
std::expected<std::vector<CodeCorrespondence>, std::string> matchByCodes(
    const cv::Mat& col_a, const cv::Mat& row_a, const cv::Mat& points_a, const cv::Mat& col_b,
    const cv::Mat& row_b, double cell_px);

// Camera A -> camera B from code correspondences and B's intrinsics (RANSAC PnP, then
// Levenberg-Marquardt on the inliers).
std::expected<Pose, std::string> cameraPoseFromCodes(const std::vector<CodeCorrespondence>& matches,
                                                     const CameraModel& camera_b);

}  // namespace procam::vision
