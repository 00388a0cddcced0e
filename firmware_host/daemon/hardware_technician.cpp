#include "firmware_host/daemon/hardware_technician.hpp"

#include <cmath>
#include <cstdio>
#include <istream>
#include <memory>
#include <ostream>

#include "firmware_host/rig_calibration/board_pose_rules.hpp"

namespace procam::host {
namespace {

// A capture as the detector wants it: 8 bits (16-bit sensors keep their top byte).
cv::Mat to8bit(const cv::Mat& m) {
  if (m.depth() == CV_8U) return m;
  cv::Mat out;
  m.convertTo(out, CV_8U, 1.0 / 256.0);
  return out;
}

std::string cameraList(const hw::UnitDescription& unit) {
  std::string s;
  for (std::size_t c = 0; c < unit.cameras.size(); ++c)
    s += (c == 0 ? "" : c + 1 == unit.cameras.size() ? " and " : ", ") + unit.cameras[c].name;
  return s;
}

// The tilt (about the board's horizontal axis, then its vertical one) of a view, in words.
std::string tiltWords(const cv::Vec2d& tilt) {
  auto part = [](double deg, const char* positive, const char* negative) {
    return std::to_string(static_cast<int>(std::lround(std::abs(deg)))) + " degrees " +
           (deg > 0 ? positive : negative);
  };
  if (tilt[0] == 0 && tilt[1] == 0)
    return "square on: facing the point between the projector and the cameras";
  std::string s = "turned from facing between the projector and the cameras by ";
  if (tilt[0] != 0) s += part(tilt[0], "top edge away from you", "top edge towards you");
  if (tilt[0] != 0 && tilt[1] != 0) s += " and ";
  if (tilt[1] != 0) s += part(tilt[1], "right edge away from you", "right edge towards you");
  return s;
}

}  // namespace

std::string boardInstruction(const hw::UnitDescription& unit, const vision::BoardSpec& board,
                             int projector, int view, int views) {
  const unit::BoardPoseOptions rules;
  const cv::Vec2d tilt = rules.tilts[static_cast<std::size_t>(view) % rules.tilts.size()];
  const std::string& name = unit.projectors[static_cast<std::size_t>(projector)].name;
  char head[160];
  std::snprintf(head, sizeof head, "board view %d of %d for projector %s: ", view + 1, views,
                name.c_str());
  return std::string(head) + "hold the " + board.describe() + " still in " + name +
         "'s light, wholly inside the view of " + cameraList(unit) +
         " where you can (every square visible, nothing covering it, a hand's width from the "
         "image edges, close enough that a square is at least " +
         std::to_string(static_cast<int>(rules.min_corner_gap_px)) +
         " camera pixels wide, no steeper than " +
         std::to_string(static_cast<int>(rules.max_incidence_deg)) + " degrees to the cameras), " +
         tiltWords(tilt) +
         (view >= static_cast<int>(rules.tilts.size()) ? ", somewhere else in the light than before"
                                                       : "") +
         "; then press Enter.";
}

std::expected<unit::BoardSession, std::string> technicianBoardSession(
    unit::PlaneCapture& capture, const hw::UnitDescription& unit, const TechnicianOptions& o,
    std::istream& in, std::ostream& out) {
  if (o.board.kind != vision::BoardKind::kChess)
    return std::unexpected("--board " + o.board.describe() +
                           ": expected a chessboard (chess:COLSxROWS:MM): the calibration refines "
                           "chessboard corners");
  if (o.views_per_projector < 3 || o.views_per_projector > 9)
    return std::unexpected("--views " + std::to_string(o.views_per_projector) +
                           ": expected 3 to 9 board views per projector (a camera-projector pair "
                           "needs 3; the planned tilts are 9)");
  if (capture.cameraCount() != static_cast<int>(unit.cameras.size()))
    return std::unexpected("technician: the capture has " + std::to_string(capture.cameraCount()) +
                           " cameras: expected the unit's " + std::to_string(unit.cameras.size()));
  unit::BoardSession s;
  s.board = o.board;
  s.views.assign(unit.projectors.size(), o.views_per_projector);
  s.no_views.assign(unit.projectors.size(), "");
  const vision::BoardSpec board = o.board;
  const int views = o.views_per_projector;
  const int max_attempts = o.max_attempts;
  s.place = [&capture, &unit, &in, &out, board, views, max_attempts](
                int projector, int view) -> std::expected<void, std::string> {
    const auto& pd = unit.projectors[static_cast<std::size_t>(projector)];
    const cv::Mat white(pd.height, pd.width, CV_8UC1, cv::Scalar(255));
    std::string why;
    for (int attempt = 1; max_attempts == 0 || attempt <= max_attempts; ++attempt) {
      out << "procamd: " << (why.empty() ? "" : why + " ")
          << boardInstruction(unit, board, projector, view, views) << std::endl;
      std::string line;
      if (!std::getline(in, line))
        return std::unexpected("the technician's input ended before board view " +
                               std::to_string(view + 1) + " for projector " + pd.name +
                               " was held: expected a line (Enter) once the board is in place");
      auto shot = capture.capturePlanes(projector, std::span<const cv::Mat>(&white, 1));
      if (!shot) return std::unexpected(shot.error());
      std::string seen, missed;
      for (std::size_t c = 0; c < unit.cameras.size(); ++c) {
        const std::string& cam = unit.cameras[c].name;
        auto det = vision::detectBoard(board, to8bit((*shot)[0][c]), pd.name + " view");
        if (det.found())
          seen += (seen.empty() ? "" : ", ") + cam;
        else
          missed += (missed.empty() ? "" : "; ") + cam + ": " + det.failure;
      }
      if (!seen.empty()) {
        out << "procamd: board found by " << seen
            << (missed.empty() ? "" : " (not by " + missed + ")") << std::endl;
        return {};
      }
      why = "The board was not found in any camera's image under " + pd.name + "'s white (" +
            missed + "): is it wholly in view and lit?";
    }
    return std::unexpected("board view " + std::to_string(view + 1) + " for projector " + pd.name +
                           ": no camera found the board in " + std::to_string(max_attempts) +
                           " attempts (" + why + ")");
  };
  return s;
}

}  // namespace procam::host
