#pragma once
// Calibration targets: their description ("chess:9x7:75"), their model points and their detection
// in an image through OpenCV.
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

enum class BoardKind { kChess, kCircles, kAsymmetricCircles };

struct BoardSpec {
  BoardKind kind = BoardKind::kChess;
  cv::Size inner;         // chess: inner corners (columns x rows); circles: circles per row x rows
  double spacing_mm = 0;  // square size, or circle centre spacing

  // Model points on the board plane (z = 0), in OpenCV's detection order.
  std::vector<cv::Point3f> objectPoints() const;
  // The board's printed area as a polygon on the board plane: the inner grid grown by
  // `margin_squares` spacings on every side (chess: 1 square reaches the outer border).
  std::vector<cv::Point2f> outline(double margin_squares) const;
  std::string describe() const;
};

// "chess:COLSxROWS:MM", "circles:COLSxROWS:MM", "acircles:COLSxROWS:MM" (asymmetric grid, OpenCV's
// convention: COLS circles per row).
std::expected<BoardSpec, std::string> parseBoardSpec(const std::string& text);

struct BoardDetection {
  std::string view;                  // a name for messages (file or folder)
  std::vector<cv::Point2f> corners;  // empty when not found
  std::string failure;               // why not, when not found
  bool found() const { return !corners.empty(); }
};

// Detects the board in an 8-bit grey image. Chessboards use OpenCV's sector-based detector
// (findChessboardCornersSB, more accurate than the classic one plus cornerSubPix), falling back to
// the classic detector with sub-pixel refinement.
BoardDetection detectBoard(const BoardSpec& board, const cv::Mat& grey, const std::string& view);

}  // namespace procam::vision
